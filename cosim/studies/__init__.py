"""Studies of many cases on Dask: sweeps, the bogie squeal study, the validation report."""
