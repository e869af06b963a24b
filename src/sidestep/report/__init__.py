"""Reports of a planned trajectory: the PNG figures written by `sidestep.report.figures`."""
