"""One way every warpdem command reports a failure: `error: <message>` on stderr, exit status 2
for bad input (a ConfigError, a Hydra override or config-group choice that does not exist, a
missing input file), 1 for a failure at run time; a traceback only when asked for (`--debug`
or HYDRA_FULL_ERROR=1)."""

from __future__ import annotations

import os
import re
import sys

from warpdem.errors import ConfigError

EXIT_OK = 0
EXIT_FAILURE = 1
EXIT_BAD_INPUT = 2
DEBUG_ENV = "HYDRA_FULL_ERROR"  # Hydra's own switch; `--debug` sets it too


def debug_requested() -> bool:
    return os.environ.get(DEBUG_ENV, "") not in ("", "0")


def request_debug():
    os.environ[DEBUG_ENV] = "1"


def print_error(message: str):
    text = str(message).strip()
    sys.stderr.write("error: " + (text[len("error: "):] if text.startswith("error: ") else text) + "\n")
    sys.stderr.flush()


def exit_code_for(exc: BaseException) -> int:
    code = getattr(exc, "exit_code", None)   # runlock.FolderLocked: 1, another run holds the folder
    if isinstance(code, int):
        return code
    if isinstance(exc, (ConfigError, FileNotFoundError, IsADirectoryError, NotADirectoryError)):
        return EXIT_BAD_INPUT
    return EXIT_FAILURE


def describe(exc: BaseException) -> str:
    """The one line printed after `error: `."""
    translated = translate_hydra_error(exc)
    if translated is not None:
        return str(translated)
    if isinstance(exc, (ConfigError, FileNotFoundError, IsADirectoryError, NotADirectoryError)):
        return str(exc)
    return (f"{type(exc).__name__}: {exc} (a failure at run time; run again with --debug for "
            f"the traceback)")


def report(exc: BaseException) -> int:
    """Print exc as one error line; returns the exit status for it."""
    translated = translate_hydra_error(exc)
    print_error(describe(exc))
    return EXIT_BAD_INPUT if translated is not None else exit_code_for(exc)


def guarded(func, *args, **kwargs) -> int:
    """func(*args) -> exit status; an exception becomes one error line and 2 or 1 (re-raised
    under --debug / HYDRA_FULL_ERROR=1). A SystemExit (argparse's --help, or its usage error as
    one `error:` line) becomes its exit status."""
    import argparse

    def one_line_usage_error(parser, message):
        # argparse prints its usage block then `prog: error: ...`; warpdem prints one line
        print_error(f"{parser.prog}: {message} (see {parser.prog} --help)")
        raise SystemExit(EXIT_BAD_INPUT)

    saved = argparse.ArgumentParser.error
    argparse.ArgumentParser.error = one_line_usage_error
    try:
        return int(func(*args, **kwargs) or 0)
    except SystemExit as exc:  # argparse: --help (0) or a usage error (2, printed above)
        if exc.code is None or isinstance(exc.code, int):
            return int(exc.code or 0)
        print_error(exc.code)
        return EXIT_FAILURE
    except KeyboardInterrupt:
        print_error("interrupted")
        return 130
    except Exception as exc:  # the boundary of the command line: everything becomes one line
        if debug_requested():
            raise
        return report(exc)
    finally:
        argparse.ArgumentParser.error = saved


# ------------------------------------------------------------------ Hydra's errors, one line each
def translate_hydra_error(exc: BaseException) -> ConfigError | None:
    """A Hydra composition or override error as a ConfigError naming the key the user wrote and
    the choices there are; None for anything else."""
    try:
        from hydra.errors import (ConfigCompositionException, InstantiationException,
                                  MissingConfigException, OverrideParseException)
    except ImportError:  # pragma: no cover - hydra is a dependency
        return None
    if isinstance(exc, ConfigError):
        return None
    if isinstance(exc, OverrideParseException):
        detail = " ".join(str(exc.message).split("\n")[1:]).strip() or str(exc.message)
        return ConfigError(f"{exc.override!r}: not an override ({detail}); allowed: key=value, "
                           f"+key=value (add), ~key (delete), group=option")
    if isinstance(exc, MissingConfigException):
        path = exc.missing_cfg_file or ""
        group, _, option = path.rpartition("/")
        options = sorted(exc.options or [])
        if group:
            return ConfigError(f"{group.replace('/', '.')} = {option!r}: no such config option; "
                               f"allowed: {', '.join(options) if options else '(none in this group)'}")
        return ConfigError(f"{first_line(str(exc))}")
    if isinstance(exc, InstantiationException):
        cause = exc.__cause__
        while cause is not None and not isinstance(cause, ConfigError):
            cause = cause.__cause__
        if cause is not None:
            return cause
        # a value of the wrong type for a plugin (a number where a list belongs, ...): the
        # config key from Hydra's message and the constructor's complaint
        text = str(exc)
        key = re.search(r"full_key: (\S+)", text)
        target = re.search(r"target '([^']+)'", text)
        inner = exc.__cause__
        why = f"{type(inner).__name__}: {inner}" if inner is not None else first_line(text)
        return ConfigError(f"{key.group(1) if key else 'config'}: {why}"
                           + (f" (building {target.group(1)})" if target else "")
                           + "; allowed: the values documented in that config group's files")
    if isinstance(exc, ConfigCompositionException):
        return ConfigError(_composition_message(exc))
    try:
        from omegaconf.errors import OmegaConfBaseException
    except ImportError:  # pragma: no cover
        return None
    if isinstance(exc, OmegaConfBaseException):
        return ConfigError(_omegaconf_message(exc))
    return None


def first_line(text: str) -> str:
    return next((line.strip() for line in text.splitlines() if line.strip()), text)


def _omegaconf_message(exc) -> str:
    key = getattr(exc, "full_key", None) or getattr(exc, "key", None)
    msg = first_line(str(getattr(exc, "msg", None) or exc))
    return f"{key}: {msg}" if key and str(key) not in msg else msg


_OVERRIDE_RE = re.compile(r"Could not override '([^']+)'")
_APPEND_RE = re.compile(r"Could not append to config. An item is already at '([^']+)'")
_DELETE_RE = re.compile(r"Could not delete from config. (?:The value of )?'([^']+)'")


def _composition_message(exc) -> str:
    text = str(exc)
    m = _OVERRIDE_RE.search(text)
    if m:
        key = m.group(1)
        return f"{key}: no such key in the config; allowed: {_known_keys(exc, key)} (add a new key with +{key}=VALUE)"
    m = _APPEND_RE.search(text)
    if m:
        return f"+{m.group(1)}: the key exists already; allowed: {m.group(1)}=VALUE (without +) to change it"
    m = _DELETE_RE.search(text)
    if m:
        return f"~{m.group(1)}: {first_line(text[m.start():])}; allowed: ~KEY of a key in the config"
    cause = exc.__cause__
    if cause is not None:
        try:
            from omegaconf.errors import OmegaConfBaseException

            if isinstance(cause, OmegaConfBaseException):
                return _omegaconf_message(cause)
        except ImportError:  # pragma: no cover
            pass
    return " ".join(line.strip() for line in text.splitlines() if line.strip())


def _known_keys(exc, key: str) -> str:
    """The keys next to `key` in the composed config, from OmegaConf's ConfigKeyError."""
    cause = exc.__cause__
    parent = getattr(cause, "parent_node", None) if cause is not None else None
    if parent is None:
        obj = getattr(cause, "object_type_str", None)
        return f"the keys of {key.rpartition('.')[0] or 'the config'}" if obj is None else obj
    try:
        keys = sorted(str(k) for k in parent.keys())
    except Exception:  # pragma: no cover - an OmegaConf node that has no keys
        return f"the keys of {key.rpartition('.')[0] or 'the config'}"
    where = key.rpartition(".")[0] or "the config"
    return f"keys of {where}: {', '.join(keys)}"
