"""`hipexo example DIR`: example files of every input hipexo reads (SIMULATED)."""

from __future__ import annotations

from pathlib import Path

import typer

from hipexo.commands.common import JSON_OPTION, SIMULATED_LABEL, emit


def example(
    folder: Path = typer.Argument(..., help="Folder to write the example files into (created)."),
    seed: int = typer.Option(0, "--seed", help="Seed of the simulated trial, breaths and study."),
    study: bool = typer.Option(True, "--study/--no-study", help="Also write a --data study folder (~30 s)."),
    as_json: bool = JSON_OPTION,
) -> None:
    """Write small SIMULATED example files of every input format (docs/your-data.md uses them)."""
    from hipexo.errors import InputError
    from hipexo.examples.generate import write_examples

    if folder.exists() and not folder.is_dir():
        raise InputError(f"{folder}: exists and is not a folder")
    files = write_examples(folder, seed=seed, study=study)
    emit({"label": SIMULATED_LABEL, "folder": folder, **{k: str(v) for k, v in files.items()}},
         as_json, "hipexo example (SIMULATED)")
