"""The `hipexo` command line. Thin: every command lives in `hipexo.commands.<name>`.

Exit codes: 0 success, 2 bad input (one line on stderr), 1 internal error.
Set HIPEXO_DEBUG=1 to see the traceback of an internal error.
"""

from __future__ import annotations

import os
import sys

import typer

# typer >= 0.2x vendors click; its exceptions live in typer._click, older ones in click.
try:
    from typer._click import exceptions as _cx
except ImportError:  # pragma: no cover - older typer
    from click import exceptions as _cx

from hipexo.errors import InputError

app = typer.Typer(
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
    help="hipexo: run a hip exoskeleton study end to end (controller, twin, analysis).",
)


@app.callback(invoke_without_command=True)
def _root(
    ctx: typer.Context,
    version: bool = typer.Option(False, "--version", help="Print the version and exit."),
) -> None:
    # A callback keeps typer in sub-command mode even while only one command is registered.
    if version:
        from hipexo import __version__

        typer.echo(__version__)
        raise typer.Exit(0)
    if ctx.invoked_subcommand is None:
        typer.echo(ctx.get_help())


#: (command name, module under hipexo.commands, function). Each module keeps heavy imports
#: inside its function so that `hipexo --help` stays fast.
COMMANDS: list[tuple[str, str, str]] = [
    ("simulate", "simulate", "simulate"),
    ("metabolic", "metabolic", "metabolic"),
    ("tune", "tune", "tune"),
    ("biomech", "biomech", "biomech"),
    ("study", "study", "study"),
    ("run", "run", "run"),
    ("emulate", "emulate", "emulate"),
    ("optimize", "optimize", "optimize"),
    ("participants", "participants", "participants"),
    ("view", "view", "view"),
]


def _register() -> None:
    import importlib

    for name, module, function in COMMANDS:
        mod = importlib.import_module(f"hipexo.commands.{module}")
        app.command(name)(getattr(mod, function))


def main(argv: list[str] | None = None) -> int:
    """Entry point. Returns the process exit code."""
    prog = "hipexo"
    try:
        _register()
        result = app(args=argv, prog_name=prog, standalone_mode=False)
        return int(result) if isinstance(result, int) else 0
    except typer.Exit as exc:
        return exc.exit_code
    except _cx.UsageError as exc:
        sys.stderr.write(f"{prog}: error: {' '.join(exc.format_message().split())}\n")
        return 2
    except InputError as exc:
        sys.stderr.write(f"{prog}: error: {exc}\n")
        return 2
    except (typer.Abort, KeyboardInterrupt):
        sys.stderr.write(f"{prog}: interrupted\n")
        return 130
    except Exception as exc:  # noqa: BLE001 - the last line of defence: no traceback for users
        if os.environ.get("HIPEXO_DEBUG"):
            raise
        sys.stderr.write(f"{prog}: internal error: {type(exc).__name__}: {exc}\n")
        return 1


def run() -> None:
    """Console-script entry point."""
    sys.exit(main())


if __name__ == "__main__":
    run()
