"""Reading configuration files (TOML or JSON) into pydantic models, with one-line errors.

A hipexo config file has one table per model, e.g.::

    [controller]
    kp = 80
    [controller.profile]
    end_pct = 35.0
    [twin]
    spring_stiffness_n_per_m = 6500
"""

from __future__ import annotations

import json
import tomllib
from pathlib import Path
from typing import TypeVar

from pydantic import BaseModel, ValidationError

from hipexo.errors import InputError

M = TypeVar("M", bound=BaseModel)


def read_config_file(path: Path) -> dict:
    """The tables of a .toml or .json config file. Raises `InputError` naming the problem."""
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: no such config file")
    text = path.read_bytes()
    try:
        if path.suffix.lower() == ".json":
            data = json.loads(text)
        else:
            data = tomllib.loads(text.decode("utf-8"))
    except (json.JSONDecodeError, tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise InputError(f"{path}: not valid {path.suffix.lstrip('.') or 'TOML'} ({exc})") from None
    if not isinstance(data, dict):
        raise InputError(f"{path}: the top level must be a table of settings")
    return data


def validation_message(exc: ValidationError) -> str:
    """The first problem of a pydantic error as 'field.sub: message'."""
    err = exc.errors()[0]
    where = ".".join(str(p) for p in err.get("loc", ())) or "value"
    more = f" (and {exc.error_count() - 1} more)" if exc.error_count() > 1 else ""
    return f"{where}: {err.get('msg', 'invalid')}{more}"


def build_model(model: type[M], data: dict, where: str = "") -> M:
    """`model(**data)`, with a validation error turned into a one-line `InputError`."""
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        prefix = f"{where}: " if where else ""
        raise InputError(f"{prefix}{validation_message(exc)}") from None


def load_section(path: Path | None, section: str, model: type[M]) -> M:
    """Model from table `section` of the config file at `path` (defaults when None/absent)."""
    if path is None:
        return model()
    data = read_config_file(path)
    unknown = set(data) - {"controller", "twin", "study", "tuning", "participants"}
    if unknown:
        raise InputError(f"{path}: unknown table(s) {', '.join(sorted(unknown))}")
    return build_model(model, data.get(section, {}), f"{path} [{section}]")
