"""The report: its build, its PDF, its pages, figures, tables and names."""
