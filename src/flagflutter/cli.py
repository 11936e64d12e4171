"""The ``flagflutter`` command line: a thin layer over the public Python functions.

Every command takes an optional positional CASE file (default: the built-in paper case),
repeatable ``--set SECTION.FIELD=VALUE`` overrides and ``--json``. With ``--json`` exactly one
JSON object is printed on stdout and nothing else (anything an analysis prints goes to stderr;
non-finite numbers become ``null``, complex numbers ``{"real": .., "imag": ..}``); otherwise the
output is human-readable. Progress and log messages go to stderr.

Bad input (:class:`flagflutter.errors.InputError`, including
:class:`flagflutter.case.CaseError`) ends the command with a one-line ``error: ...`` on stderr
and exit status 2, without a traceback. Analysis modules are imported inside the commands, so
this module imports without them.
"""

from __future__ import annotations

import contextlib
import enum
import functools
import importlib
import json
import math
import sys
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Annotated, Any, TypeVar

import typer
from rich.console import Console
from rich.table import Table

from flagflutter import __version__
from flagflutter.case import Aerodynamics, Case, apply_overrides, case_to_toml, load_case
from flagflutter.errors import InputError
from flagflutter.jsonable import dumps_json, to_jsonable

__all__ = ["AeroModel", "app", "dumps_json", "main", "to_jsonable"]

EXIT_INPUT_ERROR = 2
"""Exit status for bad input (as for a command-line usage error)."""
EXIT_UNAVAILABLE = 1
"""Exit status when a command's analysis module is not installed."""


class AeroModel(enum.StrEnum):
    """Aerodynamic model of the flutter analysis."""

    FULL = "full"
    """The full discrete-time vortex lattice (Eq. 24)."""
    ROM = "rom"
    """The reduced-order model on aerodynamic eigenmodes (Eq. 25)."""


# ---------------------------------------------------------------------------------------------
# plumbing shared by the commands

F = TypeVar("F", bound=Callable[..., Any])


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


def _handles_input_errors(func: F) -> F:
    """Turn :class:`InputError` into ``error: ...`` on stderr and exit status 2."""

    @functools.wraps(func)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return func(*args, **kwargs)
        except InputError as exc:
            typer.echo(f"error: {_one_line(exc)}", err=True)
            raise typer.Exit(EXIT_INPUT_ERROR) from None

    return wrapper  # type: ignore[return-value]


def _stderr() -> Console:
    return Console(stderr=True, highlight=False)


def _stdout() -> Console:
    return Console(highlight=False)


def _case(path: Path | None, overrides: list[str] | None) -> Case:
    """Load the case file (or the built-in case) and apply ``--set`` overrides."""
    case = load_case(path)
    return apply_overrides(case, overrides) if overrides else case


def _function(module: str, name: str) -> Callable[..., Any]:
    """Import ``module.name`` at call time; exit 1 with a message if it does not exist."""
    try:
        mod = importlib.import_module(module)
    except ModuleNotFoundError as exc:
        if exc.name is None or not module.startswith(exc.name):
            raise  # the module exists but one of its own imports is missing: a real error
        mod = None
    func = getattr(mod, name, None)
    if not callable(func):
        typer.echo(f"error: {module}.{name} is not available in this installation", err=True)
        raise typer.Exit(EXIT_UNAVAILABLE)
    return func


@contextlib.contextmanager
def _stdout_to_stderr() -> Iterator[None]:
    """Send anything printed to stdout by an analysis to stderr (stdout is for results)."""
    with contextlib.redirect_stdout(sys.stderr):
        yield


def _emit(result: Any, as_json: bool, title: str) -> None:
    """Print a result: one JSON object, or rich tables of its ``to_dict()``."""
    if as_json:
        data = to_jsonable(result)
        if not isinstance(data, dict):
            raise TypeError(f"a result must convert to a JSON object, got {type(data).__name__}")
        typer.echo(dumps_json(data))
        return
    console = _stdout()
    if hasattr(result, "__rich__") or hasattr(result, "__rich_console__"):
        console.print(result)
        return
    for table in _tables(to_jsonable(result), title):
        console.print(table)


def _fmt_cell(value: Any) -> str:
    if value is None or value == []:
        return "-"
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, dict) and set(value) == {"real", "imag"}:
        re, im = value["real"], value["imag"]
        if isinstance(re, float | int) and isinstance(im, float | int):
            return f"{re:.6g}{im:+.6g}j"
    if isinstance(value, list | dict):
        text = json.dumps(value)
        return text if len(text) <= 60 else text[:57] + "..."
    return str(value)


def _tables(data: Any, title: str) -> list[Table]:
    """Generic rich tables of a JSON-like result.

    Scalars form a two-column table; lists of equal length form one table with a column each;
    lists of records form a table with a column per key; nested objects recurse.
    """
    if not isinstance(data, dict):
        table = Table(title=title)
        table.add_column("value")
        table.add_row(_fmt_cell(data))
        return [table]
    scalars: dict[str, Any] = {}
    columns: dict[int, dict[str, list[Any]]] = {}
    nested: list[Table] = []
    for key, value in data.items():
        is_complex = isinstance(value, dict) and set(value) == {"real", "imag"}
        if isinstance(value, dict) and not is_complex:
            nested += _tables(value, f"{title}: {key}")
        elif isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
            nested += _records(value, f"{title}: {key}")
        elif isinstance(value, list) and value and all(isinstance(v, str) for v in value):
            scalars[key] = "; ".join(value)
        elif isinstance(value, list) and value and not any(isinstance(v, list) for v in value):
            columns.setdefault(len(value), {})[key] = value
        else:
            scalars[key] = value
    tables: list[Table] = []
    if scalars:
        table = Table(title=title)
        table.add_column("quantity")
        table.add_column("value", justify="right")
        for key, value in scalars.items():
            table.add_row(key, _fmt_cell(value))
        tables.append(table)
    for group in columns.values():
        table = Table(title=title if not tables else None)
        table.add_column("#", justify="right")
        for key in group:
            table.add_column(key, justify="right")
        for i, row in enumerate(zip(*group.values(), strict=True)):
            table.add_row(str(i + 1), *(_fmt_cell(v) for v in row))
        tables.append(table)
    return tables + nested


def _records(rows: list[dict[str, Any]], title: str) -> list[Table]:
    keys = list(dict.fromkeys(k for row in rows for k in row))
    table = Table(title=title)
    for key in keys:
        table.add_column(key, justify="right")
    for row in rows:
        table.add_row(*(_fmt_cell(row.get(k)) for k in keys))
    return [table]


# ---------------------------------------------------------------------------------------------
# the app

app = typer.Typer(
    name="flagflutter",
    help="Flutter and limit cycle oscillations of a cantilevered plate behind a rigid support "
    "(Tang, Yamamoto & Dowell 2003).",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_show_locals=False,
)
case_app = typer.Typer(help="Show and check case files.", no_args_is_help=True)
aero_app = typer.Typer(
    help="Rigid-wing checks of the vortex lattice (steady lift slope, harmonic heave).",
    no_args_is_help=True,
)
app.add_typer(case_app, name="case")
app.add_typer(aero_app, name="aero")

CaseArg = Annotated[
    Path | None,
    typer.Argument(
        metavar="CASE",
        help="TOML case file; default: the built-in paper case.",
        show_default=False,
    ),
]
SetOpt = Annotated[
    list[str] | None,
    typer.Option(
        "--set",
        "-s",
        metavar="SECTION.FIELD=VALUE",
        help="Override one case field, e.g. --set lattice.spanwise=10 (repeatable).",
        show_default=False,
    ),
]
JsonOpt = Annotated[
    bool, typer.Option("--json", help="Print exactly one JSON object on stdout and nothing else.")
]


def _version(value: bool) -> None:
    if value:
        typer.echo(f"flagflutter {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: Annotated[
        bool,
        typer.Option(
            "--version", callback=_version, is_eager=True, help="Print the version and exit."
        ),
    ] = False,
) -> None:
    """Flutter and LCO of a cantilevered plate in axial flow (Tang, Yamamoto & Dowell 2003)."""


@case_app.command("show")
@_handles_input_errors
def case_show(case: CaseArg = None, overrides: SetOpt = None, as_json: JsonOpt = False) -> None:
    """Print the case (after --set overrides) as commented TOML that reloads unchanged."""
    c = _case(case, overrides)
    if as_json:
        typer.echo(dumps_json(c.model_dump(mode="json")))
    else:
        typer.echo(case_to_toml(c), nl=False)


@case_app.command("check")
@_handles_input_errors
def case_check(case: CaseArg = None, overrides: SetOpt = None, as_json: JsonOpt = False) -> None:
    """Validate a case file and print "ok" (or the first problem, with exit status 2)."""
    c = _case(case, overrides)
    if as_json:
        typer.echo(dumps_json({"ok": True, "name": c.name}))
    else:
        typer.echo("ok")


@app.command("modes")
@_handles_input_errors
def modes(case: CaseArg = None, overrides: SetOpt = None, as_json: JsonOpt = False) -> None:
    """Natural frequencies and mode shapes of the plate in vacuo."""
    c = _case(case, overrides)
    run_modes = _function("flagflutter.linear.natural_modes", "run_modes")
    _stderr().print(f"modes: case '{c.name}', n_x = {c.model.modes}")
    with _stdout_to_stderr():
        result = run_modes(c)
    _emit(result, as_json, f"modes of case '{c.name}'")


@app.command("flutter")
@_handles_input_errors
def flutter(
    case: CaseArg = None,
    overrides: SetOpt = None,
    aero: Annotated[
        AeroModel, typer.Option(help="Aerodynamics: the full lattice or the reduced-order model.")
    ] = AeroModel.FULL,
    rom_modes: Annotated[
        int, typer.Option(help="Aerodynamic eigenmodes kept by --aero rom (the paper's Ra).")
    ] = 11,
    speed_min: Annotated[float, typer.Option(help="Lowest flow speed searched, m/s.")] = 1.0,
    speed_max: Annotated[float, typer.Option(help="Highest flow speed searched, m/s.")] = 80.0,
    save: Annotated[
        Path | None,
        typer.Option(
            help="Write the damping and frequency of every branch against speed (paper Fig. 4) "
            "and the flutter mode to .nc (NetCDF, needs xarray), or the branches to .csv.",
            show_default=False,
        ),
    ] = None,
    as_json: JsonOpt = False,
) -> None:
    """Linear flutter: the lowest flow speed at which an aeroelastic mode becomes unstable."""
    c = _case(case, overrides)
    if not (math.isfinite(speed_min) and speed_min > 0.0):
        raise InputError(f"--speed-min: must be > 0 m/s (got {speed_min!r})")
    if not (math.isfinite(speed_max) and speed_max > speed_min):
        raise InputError(
            f"--speed-max: must be > --speed-min = {speed_min:g} m/s (got {speed_max!r})"
        )
    if rom_modes < 1:
        raise InputError(f"--rom-modes: must be >= 1 (got {rom_modes})")
    run_flutter = _function("flagflutter.linear.flutter", "run_flutter")
    rom = f", {rom_modes} aerodynamic modes" if aero is AeroModel.ROM else ""
    _stderr().print(
        f"flutter: case '{c.name}', aero {aero.value}{rom}, U in [{speed_min:g}, {speed_max:g}] m/s"
    )
    if save is not None and save.suffix.lower() not in (".nc", ".csv"):
        raise InputError(f"--save: the file must end in .nc or .csv (got '{save}')")
    with _stdout_to_stderr(), _progress(not as_json, "tracking eigenvalues") as advance:
        result = run_flutter(
            c,
            aero=aero.value,
            rom_modes=rom_modes,
            speed_range=(speed_min, speed_max),
            progress=advance,
        )
    if save is not None:
        save.parent.mkdir(parents=True, exist_ok=True)
        if save.suffix.lower() == ".nc":
            result.to_dataset().to_netcdf(save)
        else:
            save.write_text(result.branches_csv())
        _stderr().print(f"wrote {save}")
    _emit(result, as_json, f"flutter of case '{c.name}'")


class NonlinearityOpt(enum.StrEnum):
    """Structural nonlinearities kept (paper Section 4.1.1)."""

    FULL = "full"
    STIFFNESS = "stiffness"
    INERTIA = "inertia"
    NONE = "none"


class DirectionOpt(enum.StrEnum):
    """Order of a speed sweep."""

    UP = "up"
    DOWN = "down"
    BOTH = "both"


class LcoModelOpt(enum.StrEnum):
    """Model of ``flagflutter lco``."""

    PAPER = "paper"
    LARGE = "large-amplitude"


class LaAerodynamicsOpt(enum.StrEnum):
    """Lattice of the large-amplitude model."""

    NONLINEAR = "nonlinear"
    LINEAR = "linear"


class LaStructureOpt(enum.StrEnum):
    """Plate of the large-amplitude model."""

    EXACT = "exact"
    LINEAR = "linear"


class LaInterfaceOpt(enum.StrEnum):
    """How the large-amplitude model's lattice sees the plate (docs/large_amplitude.md)."""

    EXACT = "exact"
    PAPER = "paper"
    PAPER_LOADS = "paper-loads"
    PAPER_DOWNWASH = "paper-downwash"


def _speed_list(text: str) -> list[float]:
    """Parse START:STOP:STEP (inclusive of STOP within round-off) or a comma list, m/s."""
    try:
        if ":" in text:
            start, stop, step = (float(v) for v in text.split(":"))
            if not (step > 0 and stop >= start > 0):
                raise ValueError
            count = int(math.floor((stop - start) / step + 1e-9)) + 1
            if count > 10000:
                raise ValueError
            return [round(start + k * step, 12) for k in range(count)]
        values = [float(v) for v in text.split(",") if v.strip()]
        if not values or min(values) <= 0:
            raise ValueError
        return values
    except ValueError:
        raise InputError(
            f"--speeds: must be START:STOP:STEP with 0 < START <= STOP and STEP > 0, or a "
            f"comma list of positive speeds in m/s (got '{text}')"
        ) from None


@app.command("lco")
@_handles_input_errors
def lco(
    case: CaseArg = None,
    overrides: SetOpt = None,
    speed: Annotated[
        float | None, typer.Option(help="Flow speed U, m/s.", show_default=False)
    ] = None,
    speed_ratio: Annotated[
        float | None,
        typer.Option(help="U / U_f of the same model (e.g. 1.017 = 30 / 29.5).",
                     show_default=False),
    ] = None,
    speeds: Annotated[
        str | None,
        typer.Option(help="A sweep: START:STOP:STEP or a comma list, m/s.", show_default=False),
    ] = None,
    direction: Annotated[
        DirectionOpt, typer.Option(help="Sweep order; each run starts from the last state.")
    ] = DirectionOpt.UP,
    aero: Annotated[
        AeroModel | None,
        typer.Option(help="Reduced-order model (the paper's choice) or full lattice "
                     "(paper model; default rom).", show_default=False),
    ] = None,
    rom_modes: Annotated[
        int | None, typer.Option(help="Aerodynamic eigenmodes of the ROM (Ra) (paper model; "
                                 "default 11).", show_default=False)
    ] = None,
    nonlinearity: Annotated[
        NonlinearityOpt | None,
        typer.Option(help="Structural nonlinearities kept (paper model; default full).",
                     show_default=False),
    ] = None,
    duration: Annotated[
        float | None,
        typer.Option(help="Simulated time per speed, s (default 20 for the paper model, 3 for "
                     "large-amplitude).", show_default=False),
    ] = None,
    initial_amplitude: Annotated[
        float, typer.Option(help="Initial trailing-edge w/L, in the shape of the flutter mode "
                            "(large-amplitude: of the first Ritz coordinate).")
    ] = 0.01,
    save: Annotated[
        Path | None,
        typer.Option(help="Single run: the time history (.nc or .csv). Sweep: one row per "
                     "speed (.csv, rewritten after each speed).", show_default=False),
    ] = None,
    as_json: JsonOpt = False,
    model: Annotated[
        LcoModelOpt, typer.Option(help="The paper's cubic model, or the large-amplitude model "
                                  "(exact plate + nonlinear vortex lattice, docs/"
                                  "large_amplitude_cli.md).")
    ] = LcoModelOpt.PAPER,
    aerodynamics: Annotated[
        LaAerodynamicsOpt | None,
        typer.Option(help="Lattice of the large-amplitude model (default nonlinear).",
                     show_default=False),
    ] = None,
    structure: Annotated[
        LaStructureOpt | None,
        typer.Option(help="Plate of the large-amplitude model (default exact).",
                     show_default=False),
    ] = None,
    interface: Annotated[
        LaInterfaceOpt | None,
        typer.Option(help="Large-amplitude model, with --aerodynamics linear: the paper's "
                     "coupling (Eqs. 5, 23) or half of it instead of the deformed-surface "
                     "one (default exact).", show_default=False),
    ] = None,
    checkpoint: Annotated[
        Path | None,
        typer.Option(help="Large-amplitude sweep: folder of per-speed results; a rerun with "
                     "the same arguments resumes after the last finished speed.",
                     show_default=False),
    ] = None,
    plot: Annotated[
        Path | None,
        typer.Option(help="Large-amplitude sweep: the amplitude/frequency figure (.png/.svg).",
                     show_default=False),
    ] = None,
) -> None:
    """Limit-cycle oscillation by nonlinear time marching, at one speed or a sweep."""
    c = _case(case, overrides)
    given = [v is not None for v in (speed, speed_ratio, speeds)]
    if sum(given) != 1:
        raise InputError("--speed: give exactly one of --speed, --speed-ratio and --speeds")
    if model is LcoModelOpt.LARGE:
        for name, value in (("--aero", aero), ("--rom-modes", rom_modes),
                            ("--nonlinearity", nonlinearity), ("--speed-ratio", speed_ratio)):
            if value is not None:
                raise InputError(f"{name}: only with --model paper (the cubic model); the "
                                 "large-amplitude model takes --aerodynamics and --structure")
        _lco_large_amplitude(c, speed=speed, speeds=speeds, direction=direction.value,
                             aerodynamics=(aerodynamics or LaAerodynamicsOpt.NONLINEAR).value,
                             structure=(structure or LaStructureOpt.EXACT).value,
                             interface=(interface or LaInterfaceOpt.EXACT).value,
                             duration=duration, initial_amplitude=initial_amplitude, save=save,
                             checkpoint=checkpoint, plot=plot, as_json=as_json)
        return
    for name, value in (("--aerodynamics", aerodynamics), ("--structure", structure),
                        ("--interface", interface), ("--checkpoint", checkpoint),
                        ("--plot", plot)):
        if value is not None:
            raise InputError(f"{name}: only with --model large-amplitude")
    aero = aero or AeroModel.ROM
    nonlinearity = nonlinearity or NonlinearityOpt.FULL
    rom_modes = 11 if rom_modes is None else rom_modes
    duration = 20.0 if duration is None else duration
    options = dict(aero=aero.value, rom_modes=rom_modes, nonlinearity=nonlinearity.value,
                   duration=duration, initial_amplitude=initial_amplitude)
    if speeds is not None:
        values = _speed_list(speeds)
        if save is not None and save.suffix.lower() != ".csv":
            raise InputError(f"--save: a sweep is saved as .csv (got '{save}')")
        lco_sweep = _function("flagflutter.cubic.lco", "lco_sweep")
        rows: list[dict] = []

        def keep(result: Any) -> None:
            rows.append(result.to_dict())
            _stderr().print(
                f"  U = {result.speed_m_s:.3f} m/s ({result.direction}): {result.outcome}, "
                f"rms w/L = {_fmt_cell(result.rms_tip_w_over_l)}"
            )
            if save is not None:
                _write_rows_csv(save, rows)

        _stderr().print(f"lco sweep: case '{c.name}', {len(values)} speeds, {direction.value}")
        with _stdout_to_stderr():
            results = lco_sweep(c, values, direction=direction.value, on_result=keep, **options)
        if as_json:
            typer.echo(dumps_json([r.to_dict() for r in results]))
        else:
            for r in results:
                _emit(r, False, f"U = {r.speed_m_s:.3f} m/s ({r.direction})")
        return
    if save is not None and save.suffix.lower() not in (".nc", ".csv"):
        raise InputError(f"--save: the file must end in .nc or .csv (got '{save}')")
    run_lco = _function("flagflutter.cubic.lco", "run_lco")
    _stderr().print(f"lco: case '{c.name}', aero {aero.value}, nonlinearity {nonlinearity.value}")
    with _stdout_to_stderr(), _progress(not as_json, "time marching") as advance:
        cb = None if advance is None else (lambda f: advance(int(1000 * f), 1000))
        result = run_lco(c, speed=speed, speed_ratio=speed_ratio, progress=cb, **options)
    if save is not None:
        save.parent.mkdir(parents=True, exist_ok=True)
        if save.suffix.lower() == ".nc":
            result.to_dataset().to_netcdf(save)
        else:
            h = result.history
            lines = ["time_s,tip_w_over_l," + ",".join(f"q{i + 1}" for i in range(h.q.shape[1]))]
            lines += [f"{t:.9g},{w:.9g}," + ",".join(f"{v:.9g}" for v in q)
                      for t, w, q in zip(h.t, h.tip, h.q, strict=True)]
            save.write_text("\n".join(lines) + "\n")
        _stderr().print(f"wrote {save}")
    _emit(result, as_json, f"lco of case '{c.name}'")


def _lco_large_amplitude(c: Case, *, speed: float | None, speeds: str | None, direction: str,
                         aerodynamics: str, structure: str, interface: str,
                         duration: float | None,
                         initial_amplitude: float, save: Path | None, checkpoint: Path | None,
                         plot: Path | None, as_json: bool) -> None:
    """``flagflutter lco --model large-amplitude`` (docs/large_amplitude_cli.md)."""
    la = "flagflutter.large_amplitude.lco"
    options = dict(aerodynamics=aerodynamics, structure=structure,
                   duration=3.0 if duration is None else duration,
                   initial_amplitude=initial_amplitude)
    err = _stderr()
    values = [speed] if speeds is None else _speed_list(speeds)
    _function(la, "check_options")(values, direction=direction, **options)
    if interface != "exact":  # to the marcher (the default keeps the checkpoint keys as they were)
        options["interface"] = interface
    if speeds is None:
        for name, value in (("--checkpoint", checkpoint), ("--plot", plot)):
            if value is not None:
                raise InputError(f"{name}: only for a sweep (--speeds)")
        if save is not None and save.suffix.lower() not in (".nc", ".csv"):
            raise InputError(f"--save: the file must end in .nc or .csv (got '{save}')")
        run = _function(la, "run_large_amplitude_lco")
        err.print(f"lco: case '{c.name}', large-amplitude model ({c.model.aerodynamics}, "
                  f"{aerodynamics} lattice, {structure} plate)")
        with _stdout_to_stderr(), _progress(not as_json, "time marching") as advance:
            cb = None if advance is None else (lambda f: advance(int(1000 * f), 1000))
            result = run(c, speed, progress=cb, **options)
        if save is not None:
            save.parent.mkdir(parents=True, exist_ok=True)
            if save.suffix.lower() == ".nc":
                result.to_dataset().to_netcdf(save)
            else:
                m = result.march
                n = m.a.shape[1]
                lines = ["time_s,tip_w_over_l,tip_x_over_l,"
                         + ",".join([f"a{i + 1}" for i in range(n)]
                                    + [f"adot{i + 1}" for i in range(n)])]
                lines += [f"{t:.9g},{w:.9g},{x:.9g}," + ",".join(f"{v:.9g}" for v in (*a, *v))
                          for t, w, x, a, v in zip(m.t, m.tip_w_over_l, m.tip_x_over_l, m.a,
                                                   m.adot, strict=True)]
                save.write_text("\n".join(lines) + "\n")
            err.print(f"wrote {save}")
        if as_json:
            typer.echo(dumps_json(result.to_dict()))
        else:
            _emit(result.summary(), False, f"lco (large-amplitude) of case '{c.name}'")
        return
    if save is not None and save.suffix.lower() != ".csv":
        raise InputError(f"--save: a sweep is saved as .csv (got '{save}')")
    if plot is not None and plot.suffix.lower() not in (".png", ".svg", ".pdf"):
        raise InputError(f"--plot: the file must end in .png, .svg or .pdf (got '{plot}')")
    sweep_fn = _function(la, "large_amplitude_sweep")
    rows: list[dict] = []
    marks: dict[int, int] = {}

    def keep(result: Any) -> None:
        rows.append(result.summary())
        err.print(f"  U = {result.speed_m_s:.3f} m/s ({result.direction}, {result.start}): "
                  f"{result.outcome}, rms w/L = {_fmt_cell(result.rms_tip_w_over_l)}, "
                  f"f = {_fmt_cell(result.frequency_hz)} Hz, {result.wall_time_s:.1f} s")
        if save is not None:
            _write_rows_csv(save, rows)

    def progress(index: int, total: int, fraction: float) -> None:
        quarter = int(4 * fraction)
        if 0 < quarter < 4 and marks.get(index, 0) < quarter:
            marks[index] = quarter
            err.print(f"    speed {index + 1}/{total}: {25 * quarter} %")

    err.print(f"lco sweep: case '{c.name}', large-amplitude model ({c.model.aerodynamics}, "
              f"{aerodynamics} lattice, {structure} plate), {len(values)} speeds, {direction}"
              + (f", checkpoint {checkpoint}" if checkpoint is not None else ""))
    with _stdout_to_stderr():
        results = sweep_fn(c, values, direction=direction, on_result=keep,
                           checkpoint=checkpoint, progress=progress, **options)
    if plot is not None:
        fig = _function("flagflutter.report.large_amplitude_figure",
                        "save_large_amplitude_figure")
        fig(plot, {f"{structure} plate + {aerodynamics} lattice": results})
        err.print(f"wrote {plot}")
    if as_json:
        typer.echo(dumps_json([r.to_dict(history=False) for r in results]))
    else:
        for r in results:
            _emit(r.summary(), False, f"U = {r.speed_m_s:.3f} m/s ({r.direction})")


class BranchNonlinearity(enum.StrEnum):
    """Structural nonlinearities of a branch (a linear system has none)."""

    FULL = "full"
    STIFFNESS = "stiffness"
    INERTIA = "inertia"


@app.command("branches")
@_handles_input_errors
def branches(
    case: CaseArg = None,
    overrides: SetOpt = None,
    aero: Annotated[
        AeroModel, typer.Option(help="Aerodynamics in the harmonic balance: the full lattice "
                                "(exact, Eq. 24) or the reduced-order model (Eq. 25).")
    ] = AeroModel.FULL,
    rom_modes: Annotated[int, typer.Option(help="Aerodynamic eigenmodes of the ROM (Ra).")] = 11,
    harmonics: Annotated[int, typer.Option(help="Harmonics H of the Fourier series.")] = 5,
    nonlinearity: Annotated[
        BranchNonlinearity, typer.Option(help="Structural nonlinearities kept.")
    ] = BranchNonlinearity.FULL,
    speed_min: Annotated[
        float | None, typer.Option(help="Stop below this speed, m/s [default: 0.5 U_f].",
                                   show_default=False)
    ] = None,
    speed_max: Annotated[
        float | None, typer.Option(help="Stop above this speed, m/s [default: 1.5 U_f].",
                                   show_default=False)
    ] = None,
    amplitude_max: Annotated[
        float, typer.Option(help="Stop above this r.m.s. trailing-edge w/L.")
    ] = 0.3,
    max_points: Annotated[int, typer.Option(help="Branch points at most.")] = 120,
    stability: Annotated[
        bool, typer.Option(help="Floquet multipliers (Hill's method) at every point.")
    ] = True,
    save: Annotated[
        Path | None,
        typer.Option(help="Write the branch to .nc (NetCDF) or .csv.", show_default=False),
    ] = None,
    plot: Annotated[
        Path | None,
        typer.Option(help="Draw amplitude and frequency against speed (.png, .svg or .pdf).",
                     show_default=False),
    ] = None,
    as_json: JsonOpt = False,
) -> None:
    """Limit-cycle branch from the flutter (Hopf) point: harmonic balance + continuation."""
    c = _case(case, overrides)
    if save is not None and save.suffix.lower() not in (".nc", ".csv"):
        raise InputError(f"--save: the file must end in .nc or .csv (got '{save}')")
    if plot is not None and plot.suffix.lower() not in (".png", ".svg", ".pdf"):
        raise InputError(f"--plot: the file must end in .png, .svg or .pdf (got '{plot}')")
    if rom_modes < 1:
        raise InputError(f"--rom-modes: must be >= 1 (got {rom_modes})")
    run_branches = _function("flagflutter.cubic.branches", "run_branches")
    _stderr().print(f"branches: case '{c.name}', aero {aero.value}, nonlinearity "
                    f"{nonlinearity.value}, H = {harmonics}")
    with _stdout_to_stderr(), _progress(not as_json, "continuation") as advance:
        result = run_branches(
            c, aero=aero.value, rom_modes=rom_modes, harmonics=harmonics,
            nonlinearity=nonlinearity.value, speed_min=speed_min, speed_max=speed_max,
            amplitude_max=amplitude_max, max_points=max_points, stability=stability,
            progress=advance,
        )
    if save is not None:
        save.parent.mkdir(parents=True, exist_ok=True)
        if save.suffix.lower() == ".nc":
            result.to_dataset().to_netcdf(save)
        else:
            _write_rows_csv(save, [p.to_dict() for p in result.points])
        _stderr().print(f"wrote {save}")
    if plot is not None:
        figure = importlib.import_module("flagflutter.report.branch_figure")
        figure.save_branch_figure(plot, [figure.branch_dict(result)])
        _stderr().print(f"wrote {plot}")
    _emit(result, as_json, f"limit-cycle branch of case '{c.name}'")


class SweepDirection(enum.StrEnum):
    """Order of a frequency sweep (``forced``)."""

    UP = "up"
    DOWN = "down"


@app.command("forced")
@_handles_input_errors
def forced(
    amplitude: Annotated[
        float,
        typer.Option(help="Trailing-edge line force F as F L^2 / D (F in N per metre of span).",
                     show_default=False),
    ],
    case: CaseArg = None,
    overrides: SetOpt = None,
    start: Annotated[float, typer.Option(help="First excitation frequency, Hz.")] = 25.0,
    stop: Annotated[float, typer.Option(help="Last excitation frequency, Hz.")] = 35.0,
    step: Annotated[float, typer.Option(help="Frequency step, Hz.")] = 0.1,
    dwell: Annotated[
        float, typer.Option(help="Simulated time per frequency, s (the paper used 20).")
    ] = 5.0,
    nonlinearity: Annotated[
        NonlinearityOpt, typer.Option(help="Structural nonlinearities kept.")
    ] = NonlinearityOpt.FULL,
    direction: Annotated[
        SweepDirection, typer.Option(help="Sweep order; each frequency starts from the last state.")
    ] = SweepDirection.UP,
    save: Annotated[
        Path | None,
        typer.Option(help="Write the swept curve and the last-second histories (.nc, needs "
                     "xarray) or the swept curve (.csv).", show_default=False),
    ] = None,
    as_json: JsonOpt = False,
) -> None:
    """Forced response in vacuo: harmonic trailing-edge force swept in frequency (paper Fig. 3)."""
    c = _case(case, overrides)
    if save is not None and save.suffix.lower() not in (".nc", ".csv"):
        raise InputError(f"--save: the file must end in .nc or .csv (got '{save}')")
    run_forced = _function("flagflutter.cubic.forced", "run_forced")
    _stderr().print(
        f"forced: case '{c.name}', amplitude {amplitude:g}, {start:g}-{stop:g} Hz step {step:g}, "
        f"{direction.value}, nonlinearity {nonlinearity.value}, dwell {dwell:g} s"
    )
    with _stdout_to_stderr(), _progress(not as_json, "frequency sweep") as advance:
        result = run_forced(c, amplitude=amplitude, start_hz=start, stop_hz=stop, step_hz=step,
                            dwell_s=dwell, nonlinearity=nonlinearity.value,
                            direction=direction.value, progress=advance)
    if result.divergence is not None:
        _stderr().print(f"forced: stopped at {result.divergence['frequency_hz']:g} Hz: "
                        f"{result.divergence['cause']}")
    if save is not None:
        save.parent.mkdir(parents=True, exist_ok=True)
        if save.suffix.lower() == ".nc":
            result.to_dataset().to_netcdf(save)
        else:
            save.write_text(result.rows_csv())
        _stderr().print(f"wrote {save}")
    _emit(result, as_json, f"forced response of case '{c.name}'")


def _write_rows_csv(path: Path, rows: list[dict]) -> None:
    """Write flat result rows as CSV, atomically (a killed run leaves the last good file)."""
    keys = [k for k, v in rows[0].items() if not isinstance(v, dict | list)]
    text = ",".join(keys) + "\n" + "".join(
        ",".join("" if r.get(k) is None else str(r.get(k)) for k in keys) + "\n" for r in rows
    )
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(text)
    tmp.replace(path)


@contextlib.contextmanager
def _progress(show: bool, label: str) -> Iterator[Callable[[int, int], None] | None]:
    """A rich progress bar on stderr, yielding a ``progress(done, total)`` callback."""
    if not show:
        yield None
        return
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    with Progress(
        TextColumn(label), BarColumn(), TextColumn("{task.completed}/{task.total}"),
        TimeElapsedColumn(), console=_stderr(), transient=True,
    ) as bar:
        task = bar.add_task(label, total=None)

        def advance(done: int, total: int) -> None:
            bar.update(task, completed=done, total=total)

        yield advance



@app.command("sweep")
@_handles_input_errors
def sweep(
    study: Annotated[
        Path | None,
        typer.Argument(metavar="STUDY", help="TOML study file (docs/studies.md).",
                       show_default=False),
    ] = None,
    out: Annotated[
        Path | None,
        typer.Option("--out", "-o", help="Study folder: points/, results.nc, results.csv; "
                     "finished points found there are not run again.", show_default=False),
    ] = None,
    workers: Annotated[
        int | None,
        typer.Option(help="Worker processes (default: the number of cores); the size of the "
                     "cluster with --scheduler local.", show_default=False),
    ] = None,
    scheduler: Annotated[
        str | None,
        typer.Option(help="Run on Dask: 'local' (a LocalCluster on this machine) or a "
                     "scheduler address tcp://host:port.", show_default=False),
    ] = None,
    retry_failed: Annotated[
        bool, typer.Option("--retry-failed", help="Run again the points that failed.")
    ] = False,
    plot: Annotated[
        Path | None,
        typer.Option("--plot", metavar="DIR", help="Draw the pictures of the finished study "
                     "in DIR (DIR/plots/*.png) and exit.", show_default=False),
    ] = None,
    as_json: JsonOpt = False,
) -> None:
    """Run a parameter study over a grid of cases, resumable, on processes or Dask."""
    study_mod = _function("flagflutter.study", "sweep")
    if plot is not None:
        if study is not None or out is not None:
            raise InputError("--plot: give only the study folder (flagflutter sweep --plot DIR)")
        files = _function("flagflutter.study", "plot_study")(plot)
        for f in files:
            _stderr().print(f"wrote {f}")
        if as_json:
            typer.echo(dumps_json({"plots": [str(f) for f in files]}))
        return
    if study is None:
        raise InputError("STUDY: give a study file (or --plot DIR)")
    if out is None:
        raise InputError("--out: give the study folder, e.g. --out results/my-study")
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    err = _stderr()
    with Progress(TextColumn("sweep"), BarColumn(), TextColumn("{task.completed}/{task.total}"),
                  TextColumn("{task.fields[info]}"), TimeElapsedColumn(), console=err,
                  transient=True) as bar:
        task = bar.add_task("sweep", total=None, info="")
        last_line = [0.0]

        def progress(p: Any) -> None:
            left = "-" if p.remaining_s is None else f"{p.remaining_s:.0f} s left"
            rate = f"{60 * p.rate_per_s:.3g}/min" if p.rate_per_s else "-"
            info = f"failed {p.failed}, running {p.running}, {rate}, {left}"
            bar.update(task, total=p.total, completed=p.finished, info=info)
            if not err.is_terminal and p.elapsed_s - last_line[0] >= 10.0:  # logs of batch jobs
                last_line[0] = p.elapsed_s
                err.print(f"sweep: {p.finished}/{p.total} done, {info}", soft_wrap=True)
            summary.update(vars(p))

        summary: dict[str, Any] = {}
        with _stdout_to_stderr():
            ds = study_mod(study, out, workers=workers, scheduler=scheduler,
                           retry_failed=retry_failed, progress=progress)
    err.print(f"sweep: {summary.get('total', 0)} points: {summary.get('skipped', 0)} on disk, "
              f"{summary.get('done', 0)} run in {summary.get('elapsed_s', 0.0):.1f} s, "
              f"{ds.attrs['failed']} failed -> {out / 'results.nc'}, {out / 'results.csv'}",
              soft_wrap=True)
    if as_json:
        typer.echo(dumps_json({"out": str(out), "points": ds.attrs["points"],
                               "failed": ds.attrs["failed"], "skipped": summary.get("skipped"),
                               "run": summary.get("done"),
                               "seconds": summary.get("elapsed_s")}))


@app.command("reproduce")
@_handles_input_errors
def reproduce(
    case: CaseArg = None,
    overrides: SetOpt = None,
    out: Annotated[
        Path, typer.Option("--out", "-o", help="Report folder (index.html, summary.json, "
                           "figures/, data/; cache/ keeps finished stages).")
    ] = Path("flagflutter-report"),
    quick: Annotated[
        bool, typer.Option("--quick", help="Coarser settings: about a minute on two cores.")
    ] = False,
    jobs: Annotated[
        int | None, typer.Option(help="Worker processes (default: up to 2).", show_default=False)
    ] = None,
    as_json: JsonOpt = False,
) -> None:
    """Run every analysis of the paper and write a report folder (open OUT/index.html)."""
    c = _case(case, overrides)
    if jobs is not None and jobs < 1:
        raise InputError(f"--jobs: must be >= 1 (got {jobs})")
    run = _function("flagflutter.report", "reproduce")
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    err = _stderr()
    err.print(f"reproduce: case '{c.name}', {'quick' if quick else 'full'} run -> {out}")
    running: dict[str, str] = {}
    with Progress(TextColumn("{task.description}"), BarColumn(),
                  TextColumn("{task.completed}/{task.total}"), TimeElapsedColumn(),
                  console=err, transient=True) as bar:
        task = bar.add_task("stages", total=None)
        titles: dict[str, str] = {}

        def progress(event: str, name: str, info: dict) -> None:
            if event == "plan":
                titles.update(dict(info["stages"]))
                bar.update(task, total=len(info["stages"]) + 2)
            elif event == "start":
                running[name] = titles.get(name, name)
            elif event == "done":
                running.pop(name, None)
                how = "cached" if info.get("cached") else f"{info.get('seconds', 0.0):.1f} s"
                bar.console.print(f"  done  {titles.get(name, name)} ({how})")
                bar.advance(task)
            bar.update(task, description="running: " + (", ".join(running.values()) or "-"))

        with _stdout_to_stderr():
            result = run(c, out=out, quick=quick, progress=progress, jobs=jobs)
    table = Table(title="stage timings", title_justify="left")
    table.add_column("stage")
    table.add_column("what")
    table.add_column("seconds", justify="right")
    for t in result.timings:
        table.add_row(t.stage, t.title, "cached" if t.cached else f"{t.seconds:.1f}")
    table.add_row("total", "", f"{result.seconds:.1f}")
    err.print(table)
    if result.figures_failed:
        err.print(f"[yellow]figures not drawn: {', '.join(result.figures_failed)}[/yellow]")
    err.print(f"report: {result.index}")
    if as_json:
        typer.echo(dumps_json(result.summary))


ChordOpt = Annotated[
    float | None,
    typer.Option(help="Wing chord, m; default: the case's c = L0 + L.", show_default=False),
]
SpanOpt = Annotated[
    float | None,
    typer.Option(help="Wing span, m; default: the case's plate.width.", show_default=False),
]
ChordwiseOpt = Annotated[
    int | None,
    typer.Option(help="Chordwise elements; default: lattice.chordwise.", show_default=False),
]
SpanwiseOpt = Annotated[
    int | None,
    typer.Option(help="Spanwise strips; default: lattice.spanwise.", show_default=False),
]
AerodynamicsOpt = Annotated[
    Aerodynamics | None,
    typer.Option(help="3d or 2d (infinite span); default: model.aerodynamics.", show_default=False),
]


def _pick(value: Any, default: Any) -> Any:
    return default if value is None else value


@aero_app.command("steady")
@_handles_input_errors
def aero_steady(
    case: CaseArg = None,
    overrides: SetOpt = None,
    chord: ChordOpt = None,
    span: SpanOpt = None,
    chordwise: ChordwiseOpt = None,
    spanwise: SpanwiseOpt = None,
    aerodynamics: AerodynamicsOpt = None,
    as_json: JsonOpt = False,
) -> None:
    """Steady lift-curve slope of a rigid flat rectangular wing by the vortex lattice."""
    c = _case(case, overrides)
    steady_lift_slope = _function("flagflutter.aero.rigid", "steady_lift_slope")
    with _stdout_to_stderr():
        result = steady_lift_slope(
            chord=_pick(chord, c.chord),
            span=_pick(span, c.plate.width),
            chordwise=_pick(chordwise, c.lattice.chordwise),
            spanwise=_pick(spanwise, c.lattice.spanwise),
            aerodynamics=_pick(aerodynamics, c.model.aerodynamics),
        )
    _emit(result, as_json, "steady lift slope")


@aero_app.command("heave")
@_handles_input_errors
def aero_heave(
    reduced_frequency: Annotated[
        float,
        typer.Option(help="Reduced frequency k = omega c / (2 U).", show_default=False),
    ],
    case: CaseArg = None,
    overrides: SetOpt = None,
    chord: ChordOpt = None,
    span: SpanOpt = None,
    chordwise: ChordwiseOpt = None,
    spanwise: SpanwiseOpt = None,
    wake_rows: Annotated[
        int | None,
        typer.Option(help="Wake rows; default: lattice.wake_rows.", show_default=False),
    ] = None,
    wake_relaxation: Annotated[
        float | None,
        typer.Option(
            help="Relaxation of the last wake row; default: lattice.wake_relaxation (0.992).",
            show_default=False,
        ),
    ] = None,
    aerodynamics: AerodynamicsOpt = None,
    as_json: JsonOpt = False,
) -> None:
    """Lift of a rigid flat wing in harmonic heave, compared with Theodorsen's function."""
    c = _case(case, overrides)
    heave_response = _function("flagflutter.aero.rigid", "heave_response")
    with _stdout_to_stderr():
        result = heave_response(
            chord=_pick(chord, c.chord),
            span=_pick(span, c.plate.width),
            chordwise=_pick(chordwise, c.lattice.chordwise),
            spanwise=_pick(spanwise, c.lattice.spanwise),
            wake_rows=_pick(wake_rows, c.lattice.wake_rows),
            wake_relaxation=_pick(wake_relaxation, c.lattice.wake_relaxation),
            reduced_frequency=reduced_frequency,
            aerodynamics=_pick(aerodynamics, c.model.aerodynamics),
        )
    _emit(result, as_json, "harmonic heave")


@app.command("bench")
@_handles_input_errors
def bench(
    case: CaseArg = None,
    overrides: SetOpt = None,
    repeat: Annotated[int, typer.Option(help="Runs per benchmark (the median is shown).")] = 3,
    march_s: Annotated[
        float, typer.Option("--march-s", help="Simulated seconds of each nonlinear march.")
    ] = 20.0,
    direct_steps: Annotated[
        int, typer.Option(help="Steps of the direct (whole Eq. 24 per step) algorithm.")
    ] = 200,
    fine: Annotated[
        bool, typer.Option("--fine/--no-fine", help="Run the fine-lattice flutter solve.")
    ] = True,
    quick: Annotated[
        bool, typer.Option("--quick", help="Smoke test: one short run of each benchmark.")
    ] = False,
    as_json: JsonOpt = False,
) -> None:
    """Time the package's analyses on a case (medians of several runs; docs/performance.md)."""
    c = _case(case, overrides)
    run_bench = _function("flagflutter.bench", "run_bench")
    err = _stderr()
    err.print(f"bench: case '{c.name}', repeat {1 if quick else repeat}"
              f"{' (quick)' if quick else ''}")
    with _stdout_to_stderr():
        result = run_bench(c, repeat=repeat, march_s=march_s, direct_steps=direct_steps,
                           fine=fine, quick=quick,
                           progress=None if as_json else (lambda name: err.print(f"  {name}")))
    _emit(result, as_json, f"benchmarks of case '{c.name}'")


def main() -> None:
    """Console-script entry point (``flagflutter``, ``python -m flagflutter``)."""
    try:
        app(prog_name="flagflutter")
    except InputError as exc:  # backstop: the commands report their own input errors
        print(f"error: {_one_line(exc)}", file=sys.stderr)
        sys.exit(EXIT_INPUT_ERROR)
