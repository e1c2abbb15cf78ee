"""The host computer's side: running programs from NumPy, program wrappers, references,
matching, feature extraction, the classifier system, plots and the command line."""
