// macro expt
