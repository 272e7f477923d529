"""The study as data and its judge: a study's folder read (settings, claims), facts, judging.

A study is a folder of data files (``cmpsci687/``, the CMPSCI 687 study, is the default);
`settings` reads its settings, sweeps and paragraphs, `claims` its claims; `facts`,
`measuring` and `judging` judge the claims. Nothing here imports the report.
"""
