"""The report's pages: what each notebook of the book calls."""
