"""The tether + cage + wake model (Driscoll, Lueck & Nahon 2000): parameters, element layout,
compiled lumped-mass kernel, wake, the stepping model and closed-form references."""
