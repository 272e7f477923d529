"""Writing results to ``--out``: the format from the extension, the file only when complete.

``-`` is CSV on standard output. A file is written to a temporary name in its
own directory and moved into place, so a failure or an interrupt leaves either
the previous file or none, never a partial one.
"""

from __future__ import annotations

import importlib.util
import os
import sys
import tempfile
from pathlib import Path

import pandas as pd

from rl687.errors import ConfigError

#: Extensions and their formats; parquet needs pyarrow or fastparquet.
FORMATS = {".csv": "csv", ".csv.gz": "csv.gz", ".parquet": "parquet"}


def _format(path: str) -> str | None:
    name = path.lower()
    for ext in sorted(FORMATS, key=len, reverse=True):
        if name.endswith(ext):
            return FORMATS[ext]
    return None


def parquet_engine() -> str | None:
    """The installed parquet engine pandas would use, or None."""
    for engine in ("pyarrow", "fastparquet"):
        if importlib.util.find_spec(engine) is not None:
            return engine
    return None


def check_out(path: str) -> None:
    """Refuse, before any work, an ``--out`` that could not be written.

    Raises
    ------
    ConfigError
        For an empty path, an unknown extension, ``.parquet`` without a parquet engine, a
        directory, or a directory that does not exist or is not writable.
    """
    if path == "-":
        return
    if not path.strip():
        raise ConfigError(
            f"--out must be a file path ending in {', '.join(FORMATS)} (or - for CSV on "
            f"standard output); got {path!r}"
        )
    fmt = _format(path)
    if fmt is None:
        raise ConfigError(
            f"--out must end in {', '.join(FORMATS)} (or be - for CSV on standard "
            f"output); got {path!r}"
        )
    if fmt == "parquet" and parquet_engine() is None:
        raise ConfigError(
            f"--out {path!r}: .parquet needs pyarrow or fastparquet, and neither is "
            f"installed; install one ('pip install pyarrow') or use .csv or .csv.gz"
        )
    target = Path(path)
    if target.is_dir():
        raise ConfigError(f"--out must be a file path, not a directory; got {path!r}")
    try:
        fd, probe = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
        os.close(fd)
        os.unlink(probe)
    except OSError as err:
        raise ConfigError(
            f"--out must be in a writable directory; got {path!r} ({err.strerror or err})"
        ) from None


def write_out(df: pd.DataFrame, path: str) -> None:
    """Write ``df`` to ``path`` in the format its extension names (`check_out` first)."""
    if path == "-":
        df.to_csv(sys.stdout, index=False)
        sys.stdout.flush()
        return
    target = Path(path)
    fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
    os.close(fd)
    try:
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # as a file opened for writing would be
        fmt = _format(path)
        if fmt == "parquet":
            df.to_parquet(tmp, index=False)
        else:
            df.to_csv(tmp, index=False, compression="gzip" if fmt == "csv.gz" else None)
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
