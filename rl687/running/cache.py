"""The results cache: one ``.npz`` file per run (one lane: a setting and a seed).

Where it is: ``$RL687_CACHE_DIR`` if set, otherwise ``.rl687-cache`` in the
working directory (`cache_dir`).

An entry holds the arrays of one run's `Episodes`, the key it was written for
and a SHA-256 checksum of those arrays. It is written to a temporary file with a
unique name in the same directory and moved into place with ``os.replace``, so a
reader sees either the whole entry or none, and two processes writing the same
entry leave one valid entry. Entries are read with ``allow_pickle=False``: nothing
is unpickled. An entry that cannot be parsed, holds arrays of the wrong name,
type or shape, was written for another key, or fails its checksum is reported
once with a `CacheWarning` naming the file, and the run is computed again (its
new entry replaces the bad one). The runs of one computation that could not be
written (a full disk) are reported together, in one `CacheWarning`
(`report_unwritten`); where `NOTICES_ENV` names a file, as in the kernels of
``rl687 report``, both kinds go to it instead, for the command to report once.

The names, types and shapes an entry declares (its zip directory and each
array's header) are checked before any array is decompressed, so an entry that
would decompress to far more than a run holds costs nothing to reject. Something
else where an entry should be, such as a directory, is reported and replaced by
the entry.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import shutil
import tempfile
import warnings
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rl687.errors import ConfigError
from rl687.learning.episodes import Episodes

#: The environment variable that moves the cache.
CACHE_ENV = "RL687_CACHE_DIR"

#: Suffix of the temporary files of writes in progress (removed by `clear`).
TMP_SUFFIX = ".npz.tmp"


class CacheWarning(UserWarning):
    """A cache entry that cannot be used, or a write that failed; the message names the file."""


def cache_dir() -> Path:
    """The results cache directory: ``$RL687_CACHE_DIR`` or ``./.rl687-cache``."""
    return Path(os.environ.get(CACHE_ENV) or ".rl687-cache")


def check_writable(directory: Path) -> None:
    """Make sure entries can be written to ``directory``, before any work is done.

    Raises
    ------
    ConfigError
        If the directory cannot be created or written to; the message says how
        to choose another (``RL687_CACHE_DIR``) or run without the cache.
    """
    try:
        directory.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(dir=directory, suffix=TMP_SUFFIX)
        os.close(fd)
        os.unlink(probe)
    except OSError as err:
        raise ConfigError(
            f"the results cache {str(directory)!r} must be a writable directory "
            f"({err.strerror or err}); set {CACHE_ENV} to a writable directory, or run "
            f"without the cache (--no-cache, cache=False)"
        ) from None


def checksum(arrays: dict[str, np.ndarray]) -> str:
    """SHA-256 of the names, dtypes, shapes and bytes of ``arrays``, in name order."""
    h = hashlib.sha256()
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        h.update(f"{name}:{a.dtype.str}:{a.shape};".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def _arrays(run: Episodes) -> dict[str, np.ndarray]:
    arrays = {"returns": run.returns, "lengths": run.lengths, "diverged": run.diverged}
    arrays.update({f"weights_{k}": v for k, v in run.weights.items()})
    return arrays


def save(directory: Path, key: str, run: Episodes, unwritten: list[str] | None = None) -> bool:
    """Write the entry of ``run`` under ``key``, atomically; return True if it was written.

    A failed write (a full disk, a directory made read-only meanwhile) leaves no
    file behind; the result itself is not lost, only not kept. Its reason (the
    system's, such as "No space left on device") is appended to ``unwritten``,
    for the caller to report once for all its runs (`report_unwritten`); without
    ``unwritten`` it is reported at once, as a `CacheWarning`.
    """
    arrays = _arrays(run)
    path = directory / f"{key}.npz"
    tmp = None
    try:
        fd, tmp = tempfile.mkstemp(dir=directory, prefix=f"{key}.", suffix=TMP_SUFFIX)
        with os.fdopen(fd, "wb") as f:
            np.savez_compressed(f, key=np.array(key), checksum=np.array(checksum(arrays)), **arrays)
        if path.is_dir() and not path.is_symlink():  # not an entry: it would stay in the way
            _remove_directory(path)
        os.replace(tmp, path)
        return True
    except OSError as err:
        _discard(tmp)
        if unwritten is not None:
            unwritten.append(str(err.strerror or err))
        else:
            _report(path, f"could not be written ({err.strerror or err}); the run is not cached")
        return False
    except BaseException:  # an interrupt: no temporary file is left behind
        _discard(tmp)
        raise


#: The environment variable naming a file to which the runs a process could not
#: cache, and the entries it found damaged, are appended instead of being warned of
#: (`report_unwritten`): ``rl687 report`` sets it for its notebooks' kernels, so
#: that what one build could not cache is said once, by the command, and never
#: becomes a page's output.
NOTICES_ENV = "RL687_CACHE_NOTICES"


def _notice(kind: str, count: int, *fields: str) -> bool:
    """Append a line ``kind, count, fields`` to the file of `NOTICES_ENV`; False if none is set."""
    path = os.environ.get(NOTICES_ENV)
    if not path:
        return False
    line = "\t".join([kind, str(count), *(" ".join(f.split()) for f in fields)]) + "\n"
    try:
        with open(path, "a", encoding="utf-8") as f:  # one short write: no lines mix
            f.write(line)
    except OSError:  # nowhere to say it either: the pages are complete all the same
        pass
    return True


def unwritten_line(
    count: int, reason: str, directory: Path | str, what: str = "the results are complete",
    then: str = "the next run",
) -> str:  # fmt: skip
    """The one line that says ``count`` runs could not be cached in ``directory``, and why."""
    runs = f"{count} run{'s' if count != 1 else ''}"
    return (
        f"{runs} could not be cached: {reason[:1].lower() + reason[1:]} at {str(directory)!r}; "
        f"{what}, {then} computes {'them' if count != 1 else 'it'} again"
    )


def report_unwritten(directory: Path, unwritten: list[str]) -> None:
    """Say once that the runs of ``unwritten`` (their reasons, from `save`) were not cached.

    To the file of `NOTICES_ENV` if it is set; otherwise as one `CacheWarning`.
    """
    if not unwritten:
        return
    reason = max(set(unwritten), key=unwritten.count)  # the commonest, as a full disk is
    if _notice("unwritten", len(unwritten), reason, str(directory)):
        return
    warnings.warn(
        CacheWarning(unwritten_line(len(unwritten), reason, directory)),
        stacklevel=3,
    )


def read_notices(path: Path) -> dict[str, list[tuple[int, str]]]:
    """The lines of a notices file (`NOTICES_ENV`), by kind: (count, text) each; {} if none."""
    out: dict[str, list[tuple[int, str]]] = {}
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except OSError:
        return out
    for line in lines:
        kind, _, rest = line.partition("\t")
        count, _, text = rest.partition("\t")
        if count.isdigit():
            out.setdefault(kind, []).append((int(count), text))
    return out


def _remove_directory(path: Path) -> None:
    """Move the directory at an entry's ``path`` aside, then remove it (see `load`)."""
    aside = tempfile.mkdtemp(dir=path.parent, prefix=f"{path.stem}.", suffix=TMP_SUFFIX)
    os.replace(path, Path(aside) / "replaced")
    shutil.rmtree(aside, ignore_errors=True)


def _discard(tmp: str | None) -> None:
    if tmp is not None and os.path.exists(tmp):
        os.unlink(tmp)


@dataclass(frozen=True)
class Expected:
    """What a valid entry of a run holds: its episodes and the shapes of its weights."""

    episodes: int
    weights: dict[str, tuple[int, ...]]


def load(directory: Path, key: str, expected: Expected) -> Episodes | None:
    """The run stored under ``key``, or None if there is no valid entry.

    A missing entry is simply None; an entry that is present but unusable is
    also reported (`CacheWarning`, once per file and reason).
    """
    path = directory / f"{key}.npz"
    if path.is_dir():
        _report(path, "is a directory, not an entry; its run is computed again and its entry "
                "replaces the directory")  # fmt: skip
        return None
    try:
        stored, problem = _read(path, key, expected)
    except FileNotFoundError:
        return None
    except Exception as err:  # a damaged file can fail in zipfile, zlib, numpy's format...
        _report(path, f"cannot be read ({type(err).__name__}: {err}); its run is computed again")
        return None
    if problem:
        _report(path, f"{problem}; its run is computed again")
        return None
    return Episodes(
        stored["returns"],
        stored["lengths"],
        stored["diverged"],
        {k[len("weights_") :]: v for k, v in stored.items() if k.startswith("weights_")},
    )


def _wanted(expected: Expected) -> dict[str, tuple[str, tuple[int, ...]]]:
    """The dtype and shape of each array of a valid entry, by name (not its key and checksum)."""
    want = {
        "returns": ("f8", (expected.episodes,)),
        "lengths": ("i8", (expected.episodes,)),
        "diverged": ("b1", (expected.episodes,)),
    }
    want.update({f"weights_{k}": ("f8", s) for k, s in expected.weights.items()})
    return want


#: The most bytes an entry's key or checksum may declare (their header included).
SMALL_MEMBER_BYTES = 4096

#: The most bytes of an array's header, beyond its data.
HEADER_BYTES = 4096


def _read(path: Path, key: str, expected: Expected) -> tuple[dict, str | None]:
    """The arrays of the entry at ``path`` and why they are not valid (None if they are).

    What each member declares (its size in the zip's directory, its type and shape
    in its ``.npy`` header) is checked before its data is decompressed; only an
    entry whose declarations are those of a run of ``expected`` is read.
    """
    want = _wanted(expected)
    with zipfile.ZipFile(path) as z:
        members = {i.filename.removesuffix(".npy"): i for i in z.infolist()}
        if {"key", "checksum"} - set(members):
            return {}, "records no key or checksum (written by an older rl687?)"
        if (arrays := set(members) - {"key", "checksum"}) != set(want):
            return {}, f"holds arrays {sorted(arrays)}, not {sorted(want)}"
        for name, info in members.items():
            if name in want:
                dtype, shape = want[name]
                limit = np.dtype(dtype).itemsize * int(np.prod(shape)) + HEADER_BYTES
            else:
                limit = SMALL_MEMBER_BYTES
            if info.file_size > limit:
                return {}, (
                    f"declares {name} of {info.file_size:,} bytes, more than the {limit:,} "
                    f"a run of this setting holds"
                )
        for name, info in members.items():
            with z.open(info) as f:
                version = np.lib.format.read_magic(f)
                header = (
                    np.lib.format.read_array_header_1_0
                    if version == (1, 0)
                    else np.lib.format.read_array_header_2_0
                )
                shape, _, dtype = header(f)
                if name in want and (dtype != np.dtype(want[name][0]) or shape != want[name][1]):
                    return {}, (
                        f"has {name} of {dtype}{list(shape)}, not "
                        f"{np.dtype(want[name][0])}{list(want[name][1])}"
                    )
        # the declarations are those of a run: now read, as numpy reads it
        with np.load(path, allow_pickle=False) as z:
            stored = {name: z[name] for name in z.files}
    return stored, _check(stored, key, expected)


def _check(stored: dict[str, np.ndarray], key: str, expected: Expected) -> str | None:
    """Why ``stored`` is not a valid entry for ``key`` and ``expected``, or None."""
    written_for, digest = stored.pop("key", None), stored.pop("checksum", None)
    if written_for is None or digest is None:
        return "records no key or checksum (written by an older rl687?)"
    if written_for.shape != () or str(written_for) != key:
        return f"was written for another key ({str(written_for)[:40]!r})"
    want = _wanted(expected)
    if set(stored) != set(want):
        return f"holds arrays {sorted(stored)}, not {sorted(want)}"
    for name, (dtype, shape) in want.items():
        a = stored[name]
        if a.dtype != np.dtype(dtype) or a.shape != shape:
            return f"has {name} of {a.dtype}{list(a.shape)}, not {np.dtype(dtype)}{list(shape)}"
    if str(digest) != checksum(stored):
        return "fails its checksum"
    return None


_reported: set[tuple[str, str]] = set()


def _report(path: Path, problem: str) -> None:
    if (str(path), problem) in _reported:
        return
    _reported.add((str(path), problem))
    if _notice("entry", 1, f"cache entry {str(path)!r} {problem}"):
        return
    warnings.warn(CacheWarning(f"cache entry {str(path)!r} {problem}"), stacklevel=3)


def entries(directory: Path) -> list[Path]:
    """The entry files in ``directory`` (none if it does not exist)."""
    return sorted(directory.glob("*.npz")) if directory.is_dir() else []


def recorded_steps(directory: Path) -> int:
    """The environment steps the entries in ``directory`` record: Σ of their episodes' lengths.

    Each entry's ``lengths`` is read as it is (``allow_pickle=False``), without the
    checks of `load`: what a finished run left in a cache it filled.
    """
    steps = 0
    for f in entries(directory):
        with np.load(f, allow_pickle=False) as z:
            steps += int(z["lengths"].sum())
    return steps


def info(directory: Path) -> dict:
    """The cache's location, number of entries and their total size in bytes."""
    files = entries(directory)
    return {
        "location": str(directory.resolve()),
        "entries": len(files),
        "bytes": sum(f.stat().st_size for f in files),
    }


def clear(directory: Path) -> int:
    """Remove every entry (and any temporary file left by a killed write); return how many.

    Raises
    ------
    ConfigError
        If an entry cannot be removed (a read-only cache): one line, naming the
        directory, the reason and how many files were removed before.
    """
    if not directory.is_dir():
        return 0
    files = entries(directory) + sorted(directory.glob(f"*{TMP_SUFFIX}"))
    for k, f in enumerate(files):
        try:
            f.unlink(missing_ok=True)
        except OSError as err:
            raise ConfigError(
                f"the results cache {str(directory)!r} cannot be cleared "
                f"({err.strerror or err}); {k} of {len(files)} files removed; make it "
                f"writable, or set {CACHE_ENV} to use another"
            ) from None
    # what was measured on the entries, for estimates (`rl687.running.rates`), goes with them
    with contextlib.suppress(OSError):
        (directory / "rates.json").unlink(missing_ok=True)
    return len(files)
