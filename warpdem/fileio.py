"""warpdem's one atomic file writer, and the check for names that become paths.

A file is written to a temp file in its own folder, flushed and fsynced, given the mode an
ordinary `open(path, "w")` would give it (0o666 less the umask: mkstemp's 0600 would hide
results from colleagues and group jobs), then renamed over the target with os.replace, so a
reader (or a crash) sees the old file or the new one, never half of one. Every writer in the
package (JSON, text, CSV, YAML records, PNG figures, exported scenes) goes through atomic_open.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import tempfile
from pathlib import Path

from warpdem.errors import ConfigError


def current_umask() -> int:
    """The process umask, read without changing it where the OS allows (Linux /proc)."""
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    mask = os.umask(0o022)   # elsewhere: the only portable way to read it is to set it
    os.umask(mask)
    return mask


def default_file_mode() -> int:
    """The mode a new file gets from open(): 0o666 less the umask (0o644 under umask 022)."""
    return 0o666 & ~current_umask()


def _fsync_dir(folder: Path) -> None:
    # the rename itself is durable only once the folder's entry is on disk
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


@contextlib.contextmanager
def atomic_open(path: str | os.PathLike, mode: str = "w", **open_kwargs):
    """Open a temp file beside `path` for writing; on a clean exit it is fsynced, given the
    umask's mode and renamed over `path`; on an exception it is removed and `path` is left as
    it was."""
    if mode not in ("w", "wb"):
        raise ValueError(f"atomic_open mode = {mode!r}; allowed: 'w', 'wb'")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, mode, **open_kwargs) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, default_file_mode())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    _fsync_dir(path.parent)


def atomic_write_text(path: str | os.PathLike, text: str, **open_kwargs) -> Path:
    open_kwargs.setdefault("encoding", "utf-8")
    with atomic_open(path, "w", **open_kwargs) as fh:
        fh.write(text)
    return Path(path)


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> Path:
    with atomic_open(path, "wb") as fh:
        fh.write(data)
    return Path(path)


def atomic_write_json(path: str | os.PathLike, data, **json_kwargs) -> Path:
    return atomic_write_text(path, json.dumps(data, **json_kwargs))


def atomic_save_figure(fig, path: str | os.PathLike, **savefig_kwargs) -> Path:
    """A matplotlib figure saved atomically; the format follows the file's suffix (.png)."""
    path = Path(path)
    savefig_kwargs.setdefault("format", path.suffix.lstrip(".") or "png")
    with atomic_open(path, "wb") as fh:
        fig.savefig(fh, **savefig_kwargs)
    return path


#: a name that becomes one path component: letters, digits, `_ . -`, not starting with a dot
#: (so neither `..` nor a hidden file), at most 128 characters
_SAFE_NAME = re.compile(r"^[A-Za-z0-9_\-][A-Za-z0-9_.\-]{0,127}$")


def check_path_name(field: str, value) -> str:
    """`value` if it is safe as a single file or folder name, else ConfigError naming `field`.

    Allowed: letters, digits, `_`, `.`, `-`; not empty, not starting with `.`, no `..`, no path
    separator, at most 128 characters. Used for every name read from a file that becomes part
    of a path (case names, record ids, run labels)."""
    if not isinstance(value, str) or not _SAFE_NAME.match(value) or ".." in value:
        raise ConfigError(f"{field} = {value!r} cannot be used as a file or folder name; allowed: "
                          "letters, digits, '_', '.', '-' (1 to 128 characters, not starting with "
                          "'.', no '..', no '/')")
    return value


def path_inside(root: str | os.PathLike, *names: str, field: str = "name") -> Path:
    """root / names..., each name checked with check_path_name, and the result checked to
    resolve inside root (a symlink out of the output folder is refused too)."""
    root = Path(root)
    for name in names:
        check_path_name(field, name)
    target = root.joinpath(*names)
    base = root.resolve()
    resolved = target.resolve()
    if resolved != base and base not in resolved.parents:
        raise ConfigError(f"{field} = {'/'.join(names)!r} leads to {str(resolved)!r}, outside the "
                          f"output folder {str(base)!r}")
    return target


def check_input_file(field: str, path, *, suffixes: tuple[str, ...] | None = None) -> Path:
    """A path read from a config or a command line, validated before use: it names an existing,
    readable regular file with one of ``suffixes`` (case-insensitive; None: any). Returns it
    absolute. Errors (ConfigError) name the field and the value."""
    if not isinstance(path, (str, os.PathLike)) or not str(path).strip():
        raise ConfigError(f"{field} = {path!r} is not a file path; allowed: a path to an existing file")
    p = Path(os.path.expanduser(str(path)))
    if suffixes is not None and p.suffix.lower() not in suffixes:
        raise ConfigError(f"{field} = {str(path)!r} has suffix {p.suffix!r}; allowed: {', '.join(suffixes)}")
    if not p.exists():
        raise ConfigError(f"{field} = {str(path)!r}: no such file (relative paths are from {os.getcwd()})")
    if not p.is_file():
        raise ConfigError(f"{field} = {str(path)!r} is not a regular file")
    if not os.access(p, os.R_OK):
        raise ConfigError(f"{field} = {str(path)!r} is not readable (permissions)")
    return p.resolve()


def read_user_text(path: str | os.PathLike, *, what: str, expected: str, max_bytes: int | None = None) -> str:
    """The text of a file a user gave (UTF-8, a BOM dropped), or ConfigError naming the file and
    why: missing, not a regular file, over `max_bytes`, or not text (a NUL byte or bytes that are
    not UTF-8, with the line they are on: a binary file given by mistake)."""
    path = Path(path)
    try:
        size = path.stat().st_size
    except FileNotFoundError:
        raise ConfigError(f"{what} {str(path)!r} cannot be read: it does not exist") from None
    except OSError as exc:
        raise ConfigError(f"{what} {str(path)!r} cannot be read: {exc.strerror}") from None
    if not path.is_file():
        raise ConfigError(f"{what} {str(path)!r} is not a file")
    if max_bytes is not None and size > max_bytes:
        raise ConfigError(f"{what} {str(path)!r} has {size} bytes; allowed: at most {max_bytes} "
                          f"(is it {expected}?)")
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise ConfigError(f"{what} {str(path)!r} cannot be read: {exc.strerror}") from None
    bad = data.find(b"\x00")
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        bad = exc.start if bad < 0 else min(bad, exc.start)
    if bad >= 0:
        line = data.count(b"\n", 0, bad) + 1
        raise ConfigError(f"{path}, line {line}: not a text file (byte 0x{data[bad]:02x} at offset {bad}); "
                          f"{expected} is expected")
    return text


def publish(tmp: str | os.PathLike, path: str | os.PathLike) -> Path:
    """Rename a file a library wrote under a temp name beside `path` (HDF5 cannot write
    through atomic_open's file object) over `path`: fsynced, given the umask's mode first, so
    `path` is the old file or the new one, whole."""
    tmp, path = Path(tmp), Path(path)
    with open(tmp, "rb+") as fh:
        os.fsync(fh.fileno())
    os.chmod(tmp, default_file_mode())
    os.replace(tmp, path)
    _fsync_dir(path.parent)
    return path


def move_aside(src: str | os.PathLike, dst: str | os.PathLike) -> Path:
    """Rename an existing file or folder out of the way (it is kept whole, nothing is written)."""
    os.replace(src, dst)
    _fsync_dir(Path(dst).parent)
    return Path(dst)
