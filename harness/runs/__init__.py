"""Running FMUs: the fmpy runner, the coupling masters and the coupled job, results folders,
and the plain C host."""
