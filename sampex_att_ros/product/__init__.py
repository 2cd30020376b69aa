"""The analysts' products: the Data Center PS-set text files and their field-line columns."""
