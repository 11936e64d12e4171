"""Command-line usage errors in the package's one-line form.

typer (click) reports a bad option value, a missing option or an unknown option with a usage
box of six lines; every other bad input of ``flagflutter`` gets one line
``error: <option>: <what is allowed> (got ...)`` and exit status 2. :class:`OneLineGroup`, the
class of the top-level typer app, turns the former into the latter: ``--aero bogus`` gives
``error: --aero: must be one of full, rom (got 'bogus')``. ``--help`` and a command group
called without a command (which prints its help) are unchanged.
"""

from __future__ import annotations

import enum
import re
import sys
from collections.abc import Sequence
from typing import Any

import typer
from typer.core import TyperGroup

try:  # the click typer uses: its own copy in typer >= 0.2x, click itself before
    from typer._click import exceptions as click_exceptions  # type: ignore[attr-defined]
except ImportError:  # pragma: no cover - older typer on click
    from click import exceptions as click_exceptions  # type: ignore[no-redef]

EXIT_USAGE = 2
"""Exit status of a usage error (as for any bad input)."""

_TYPE_WORDS = {"float": "a number", "int": "an integer", "bool": "true or false",
               "str": "text"}


def _got(exc: BaseException) -> str:
    """`` (got 'x')`` from the validation error behind ``exc``, or ``""``."""
    cause = exc.__cause__
    errors = getattr(cause, "errors", None)
    if callable(errors):
        with_input = [e for e in errors() if "input" in e]
        if with_input:
            return f" (got '{with_input[0]['input']}')"
    return ""


def _enum_of(param: Any) -> type[enum.Enum] | None:
    """The Enum class of an option's annotation (``None`` if it is not an enumerated one)."""
    annotation = getattr(getattr(param, "type_descriptor", None), "annotation", None)
    if isinstance(annotation, type) and issubclass(annotation, enum.Enum):
        return annotation
    return None


def _name(param: Any) -> str:
    """How the user types a parameter: its longest option name, or its metavar."""
    opts: Sequence[str] = getattr(param, "opts", None) or ()
    if getattr(param, "param_type_name", "") == "option" and opts:
        return max(opts, key=len)
    return getattr(param, "metavar", None) or (getattr(param, "name", "") or "ARGUMENT").upper()


def _first_sentence(text: str | None) -> str:
    text = " ".join((text or "").split())
    return text.split(". ")[0].rstrip(".") if text else ""


def usage_message(exc: Exception) -> str:
    """The one-line message (without ``error: ``) of a click usage error.

    Parameters
    ----------
    exc
        A ``UsageError`` of the click typer uses (``BadParameter``, ``MissingParameter``,
        ``NoSuchOption``, ``BadOptionUsage``, ...).

    Returns
    -------
    str
        E.g. ``"--aero: must be one of full, rom (got 'bogus')"``,
        ``"--speed-min: must be a number (got 'abc')"``,
        ``"--amplitude: required (Trailing-edge line force F as F L^2 / D ...)"``.
    """
    ctx = getattr(exc, "ctx", None)
    command = getattr(ctx, "command_path", "flagflutter")
    message = " ".join(str(getattr(exc, "message", exc)).split())
    param = getattr(exc, "param", None)
    if isinstance(exc, click_exceptions.MissingParameter) and param is not None:
        what = _first_sentence(getattr(param, "help", None))
        return f"{_name(param)}: required" + (f" ({what})" if what else "")
    if isinstance(exc, click_exceptions.BadParameter) and param is not None:
        name = _name(param)
        kind = _enum_of(param)
        if kind is not None:
            allowed = ", ".join(str(m.value) for m in kind)
            return f"{name}: must be one of {allowed}{_got(exc)}"
        annotation = getattr(getattr(param, "type_descriptor", None), "annotation", None)
        word = _TYPE_WORDS.get(getattr(annotation, "__name__", ""))
        if word is not None:
            return f"{name}: must be {word}{_got(exc)}"
        return f"{name}: {message.removeprefix('Value error, ')}{_got(exc)}"
    if isinstance(exc, click_exceptions.NoSuchOption):
        options = sorted(exc.possibilities or ())
        hint = f"; did you mean {' or '.join(options)}?" if options else ""
        return f"{exc.option_name}: no such option of '{command}' (see {command} --help{hint})"
    if isinstance(exc, click_exceptions.BadOptionUsage):
        name = exc.option_name
        rest = message.removeprefix(f"Option '{name}' ").rstrip(".")
        rest = {"requires an argument": "needs a value"}.get(rest, rest)
        return f"{name}: {rest}"
    match = re.fullmatch(r"No such command '(.*)'\.?", message)
    if match:
        group = getattr(ctx, "command", None)
        names = group.list_commands(ctx) if hasattr(group, "list_commands") else []
        listed = f" (commands: {', '.join(names)})" if names else ""
        return f"{match.group(1)}: no such command of '{command}'{listed}"
    match = re.fullmatch(r"Got unexpected extra arguments?(?:\(s\))? \((.*)\)", message)
    if match:
        return f"{match.group(1)}: unexpected extra argument of '{command}' (see {command} --help)"
    return f"{command}: {message}"


class OneLineGroup(TyperGroup):
    """The top-level typer group: usage errors as one line ``error: ...``, exit status 2."""

    def main(self, args: Sequence[str] | None = None, prog_name: str | None = None,
             complete_var: str | None = None, standalone_mode: bool = True,
             **extra: Any) -> Any:
        """Run the command line; see :func:`usage_message` for what a usage error prints."""
        if not standalone_mode:
            return super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        try:
            code = super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        except click_exceptions.NoArgsIsHelpError as exc:  # a group without its command
            from typer import rich_utils

            rich_utils.rich_format_error(exc)
            sys.exit(exc.exit_code)
        except click_exceptions.UsageError as exc:
            typer.echo(f"error: {usage_message(exc)}", err=True)
            sys.exit(EXIT_USAGE)
        except click_exceptions.ClickException as exc:
            typer.echo(f"error: {' '.join(exc.format_message().split())}", err=True)
            sys.exit(exc.exit_code)
        except typer.Abort:
            typer.echo("Aborted!", err=True)
            sys.exit(1)
        sys.exit(code if isinstance(code, int) else 0)
