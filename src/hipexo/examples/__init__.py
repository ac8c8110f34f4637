"""Example files of every input hipexo reads, all SIMULATED (`hipexo example DIR`)."""
