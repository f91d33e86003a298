"""Running FMUs: the fmpy runner, the coupling masters and the coupled job, results folders,
the plain C host, and the monolithic reference from a Vessel FMU's resources."""
