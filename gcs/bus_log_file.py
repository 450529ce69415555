"""Bus-log files on disk: plain JSON lines, or compressed by the file's name (`--log
FILE.jsonl.gz` gzip, `--log FILE.jsonl.zst` Zstandard). Every line is the same JSON either way
(DESIGN.md's bus-log contract); a large planning run's log shrinks many times over, and
`gcs replay` reads all three forms, told apart by their first bytes, not by the name."""

from __future__ import annotations

import io
from pathlib import Path
from typing import TextIO

GZIP_MAGIC = b"\x1f\x8b"
ZSTD_MAGIC = b"\x28\xb5\x2f\xfd"
#: Zstandard level 3 (its default): about gzip's ratio on JSON lines at several times its speed.
ZSTD_LEVEL = 3
GZIP_LEVEL = 6


def compression_of(path: str | Path) -> str:
    """ "gz", "zst" or "" (plain), from the file name a user gave."""
    suffix = Path(path).suffix.lower()
    return {".gz": "gz", ".zst": "zst", ".zstd": "zst"}.get(suffix, "")


def open_log_writer(path: str | Path) -> TextIO:
    """A text file for bus-log lines, compressed as its name asks; close() finishes the
    compressed stream. OSError as open() raises it."""
    kind = compression_of(path)
    # the codecs are imported when asked for: a command without a log does without them
    if kind == "gz":
        import gzip

        return gzip.open(path, "wt", encoding="utf-8", compresslevel=GZIP_LEVEL)
    if kind == "zst":
        import zstandard

        raw = open(path, "wb")  # noqa: SIM115 - closed with the writer
        try:
            stream = zstandard.ZstdCompressor(level=ZSTD_LEVEL).stream_writer(raw, closefd=True)
        except BaseException:
            raw.close()
            raise
        return io.TextIOWrapper(stream, encoding="utf-8", write_through=False)
    return open(path, "w", encoding="utf-8")  # noqa: SIM115 - closed by the caller


class LogFileError(ValueError):
    """A bus-log file that cannot be read; the message names the file and the problem."""


def read_log_text(path: str | Path) -> str:
    """The whole text of a bus log, whichever form it is in (by its first bytes)."""
    p = Path(path)
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise LogFileError(f"{p}: cannot read: {exc.strerror or exc}") from None
    import gzip

    import zstandard

    try:
        if data.startswith(GZIP_MAGIC):
            data = gzip.decompress(data)
        elif data.startswith(ZSTD_MAGIC):
            with zstandard.ZstdDecompressor().stream_reader(io.BytesIO(data)) as reader:
                data = reader.read()
    except (OSError, EOFError, zstandard.ZstdError) as exc:
        raise LogFileError(f"{p}: damaged compressed log: {exc}") from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise LogFileError(f"{p}: not UTF-8 text: {exc.reason}") from None
