# Type stub of spot (generated from the docstrings would be better; kept by hand).
