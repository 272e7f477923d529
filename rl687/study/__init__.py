"""The study reproduced: its settings and claims as data, and the judge that reads them."""
