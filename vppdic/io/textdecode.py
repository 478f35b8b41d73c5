"""Strict decoding of a lab log's bytes to text (one job of the lab-log readers,
:mod:`vppdic.io.tabular`): UTF-8 unless an encoding is named, and a decode that only looks
successful (replacement characters, C1 controls, mojibake, UTF-16 read as bytes, NUL blocks)
is an error naming the file and line.
"""
from __future__ import annotations

import re
from pathlib import Path

#: single-byte Windows code pages a localized load-frame PC may write
SUGGESTED_ENCODINGS = ("cp1252", "cp1250")


class LogFormatError(ValueError):
    """A lab log could not be read; the message names file, line and field."""


def decode_text(path: Path, encoding: str | None) -> tuple[str, str]:
    """Decode a lab file strictly and reject decodes that only *look* successful.

    ``encoding=None`` accepts UTF-8 (with or without BOM) only; anything else must be named,
    because cp1250 and cp1252 both decode almost any byte string without error. With an
    explicit encoding the text is checked for U+FFFD replacement characters, C1 control
    characters and UTF-8 mojibake (e.g. ``Ã©`` for ``é``). Returns (text, encoding used).
    """
    raw = path.read_bytes()
    if encoding is None:
        _check_wide_unicode(path, raw)
        try:
            text = raw.decode("utf-8-sig")
            _check_decoded(path, text, "utf-8")
            return text, "utf-8"
        except UnicodeDecodeError as exc:
            line = raw[:exc.start].count(b"\n") + 1
            bad = raw[exc.start:exc.start + 1]
            opts = []
            for enc in SUGGESTED_ENCODINGS:
                try:
                    shown = raw.splitlines()[line - 1].decode(enc)
                    opts.append(f"{enc} reads it as {shown.strip()[:60]!r}")
                except UnicodeDecodeError:
                    pass
            raise LogFormatError(
                f"{path}: line {line}: byte {bad!r} is not UTF-8; the file was written in a "
                f"local code page. Give its encoding (manifest load_log.encoding / "
                f"encoding=...), e.g. {' or '.join(SUGGESTED_ENCODINGS)}"
                + (f" ({'; '.join(opts)})" if opts else "")) from None
    try:
        text = raw.decode(encoding)
    except LookupError:
        raise LogFormatError(f"{path}: unknown encoding {encoding!r}; expected a Python codec "
                             f"name such as utf-8, cp1252 or cp1250") from None
    except UnicodeDecodeError as exc:
        line = raw[:exc.start].count(b"\n") + 1
        raise LogFormatError(f"{path}: line {line}: byte {raw[exc.start:exc.start + 1]!r} is not "
                             f"valid {encoding}; the file is in another encoding (try utf-8, "
                             f"{', '.join(SUGGESTED_ENCODINGS)})") from None
    if text.startswith("\ufeff"):
        text = text[1:]
    _check_decoded(path, text, encoding)
    return text, encoding


_WIDE_BOMS = ((b"\xff\xfe\x00\x00", "UTF-32", "utf-32"), (b"\x00\x00\xfe\xff", "UTF-32", "utf-32"),
              (b"\xff\xfe", "UTF-16", "utf-16"), (b"\xfe\xff", "UTF-16", "utf-16"))


def _check_wide_unicode(path: Path, raw: bytes) -> None:
    """UTF-16/32 text (Excel's "Unicode Text" export) is named as such, never taken for a
    single-byte code page: the advice is ``encoding: utf-16`` or a UTF-8 re-export."""
    for bom, name, codec in _WIDE_BOMS:
        if raw.startswith(bom):
            break
    else:
        head = raw[:4096]
        if len(head) < 4 or head.count(0) < len(head) // 3:
            return
        name, codec = "UTF-16", "utf-16-le" if head[1::2].count(0) > head[0::2].count(0) else "utf-16-be"
    raise LogFormatError(f"{path}: the file is {name} text (e.g. Excel's 'Unicode Text' export), "
                         f"not UTF-8 or a code page; give its encoding (manifest "
                         f"load_log.encoding / pressure_log.encoding / video_gauge.encoding: "
                         f"{codec}) or re-export it as 'CSV UTF-8'")


def _check_decoded(path: Path, text: str, encoding: str) -> None:
    """Reject decoded text with U+FFFD, C1 controls or mojibake (see :func:`decode_text`)."""
    utf = encoding.lower().replace("-", "").replace("_", "").startswith("utf")
    for lineno, line in enumerate(text.splitlines(), start=1):
        if "\x00" in line:  # a block of NULs: a copy cut off or a disk error, never text
            raise LogFormatError(f"{path}: line {lineno}: contains NUL bytes (binary content, "
                                 f"{line.count(chr(0))} of them); expected a text export (the "
                                 f"file is damaged: copy it again from the lab PC)")
        if "\ufffd" in line:
            raise LogFormatError(f"{path}: line {lineno}: contains U+FFFD replacement characters "
                                 f"({line.strip()[:60]!r}): the file was damaged by an earlier "
                                 f"bad conversion; re-export it from the load-frame software")
        if re.search("[\u0080-\u009f]", line):
            raise LogFormatError(f"{path}: line {lineno}: decoding as {encoding} gives control "
                                 f"characters ({line.strip()[:60]!r}); this is not the file's "
                                 f"encoding (try utf-8 or {', '.join(SUGGESTED_ENCODINGS)})")
        if not utf and _is_utf8_mojibake(line, encoding):
            raise LogFormatError(f"{path}: line {lineno}: decoding as {encoding} gives mojibake "
                                 f"({line.strip()[:60]!r}); the file is UTF-8: drop the "
                                 f"encoding option (or pass encoding='utf-8')")
        if utf and _is_double_encoded(line):
            raise LogFormatError(f"{path}: line {lineno}: text is UTF-8 encoded twice "
                                 f"({line.strip()[:60]!r}, mojibake such as 'Ã¼' for 'ü'); "
                                 f"re-export the file from the load-frame software")


def _is_utf8_mojibake(line: str, encoding: str) -> bool:
    """True when the non-ASCII bytes of ``line`` (in ``encoding``) are valid UTF-8 sequences.

    Text really written in a single-byte code page almost never forms valid multi-byte UTF-8
    (``é`` is the lone byte 0xE9), whereas a UTF-8 file read as cp1252 always does (``Ã©``).
    """
    raw = line.encode(encoding, errors="replace")
    if all(b < 0x80 for b in raw):
        return False
    try:
        raw.decode("utf-8")
        return True
    except UnicodeDecodeError:
        return False


def _is_double_encoded(line: str) -> bool:
    """True when a UTF-8 line is really UTF-8 bytes shown through cp1252 and encoded again."""
    if line.isascii():
        return False
    for enc in SUGGESTED_ENCODINGS:
        try:
            line.encode(enc).decode("utf-8")
            return True
        except UnicodeError:
            continue
    return False
