import pytest
from pydantic import BaseModel, Field

from hipexo.config.files import load_section
from hipexo.errors import InputError


class Demo(BaseModel):
    gain: float = Field(1.0, ge=0.0)
    name: str = "x"


def test_load_section_toml_and_json(tmp_path):
    toml = tmp_path / "c.toml"
    toml.write_text("[controller]\ngain = 2.5\n")
    assert load_section(toml, "controller", Demo).gain == 2.5
    assert load_section(toml, "twin", Demo).gain == 1.0  # absent table: defaults
    js = tmp_path / "c.json"
    js.write_text('{"twin": {"gain": 3}}')
    assert load_section(js, "twin", Demo).gain == 3.0


@pytest.mark.parametrize(
    "text, match",
    [
        ("[controller\n", "not valid"),
        ("[controller]\ngain = -1\n", r"\[controller\]: gain"),
        ("[nonsense]\n", "unknown table"),
    ],
)
def test_bad_files_are_one_line_input_errors(tmp_path, text, match):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(InputError, match=match) as info:
        load_section(path, "controller", Demo)
    assert "\n" not in str(info.value)


def test_missing_file(tmp_path):
    with pytest.raises(InputError, match="no such config file"):
        load_section(tmp_path / "nope.toml", "controller", Demo)
