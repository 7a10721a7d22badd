"""The `mil` command's help: a real description, every default shown once."""
from __future__ import annotations

import re

import pytest

from mil.cli import COMMANDS, main


def help_text(capsys, *args: str) -> str:
    with pytest.raises(SystemExit) as exit_:
        main([*args, "--help"])
    assert exit_.value.code == 0
    return re.sub(r"\s+", " ", capsys.readouterr().out)  # argparse wraps lines


def test_top_level_help_describes_the_pipeline(capsys):
    text = help_text(capsys)
    assert "Model-in-the-loop verification of adaptive cruise control" in text
    assert "Thin" not in text and "``mil``" not in text
    for name in COMMANDS:
        assert f"mil {name}" in text
    assert "Exit codes: 0 passed, 1 a requirement failed, 2 bad input" in text


@pytest.mark.parametrize("command, option, default", [
    ("train", "--seed SEED", "0"), ("train", "--lr LR", "0.0001"),
    ("train", "--max-epochs MAX_EPOCHS", "300"), ("train", "--model {lstm,ann}", "lstm"),
    ("evaluate", "--seeds SEEDS", "0,1,2"), ("evaluate", "--model MODEL", "all"),
    ("evaluate", "--batch-size BATCH_SIZE", "16"), ("train", "--device {auto,cpu,cuda}", "auto"),
])
def test_every_default_is_shown(capsys, command, option, default):
    text = help_text(capsys, command)
    options = text.split(" options: ", 1)[1]  # past the usage line
    after = options.split(option, 1)[1].split(" --", 1)[0]
    assert f"(default: {default})" in after, after


@pytest.mark.parametrize("command", COMMANDS)
def test_no_default_is_shown_twice(capsys, command):
    text = help_text(capsys, command)
    assert not re.search(r"\(default[^)]*\) \(default", text)
    assert "(default: None)" not in text and "(default: [])" not in text


def test_the_parser_imports_no_heavy_library():
    """`mil --help` (and every command's start) builds the parser of every subcommand: that
    must not load numpy, pandas, torch, CasADi or fmpy (they load inside each command's run)."""
    import subprocess
    import sys

    code = ("import sys; from mil.cli import build_parser; build_parser(); "
            "print(sorted(m for m in ('numpy', 'pandas', 'torch', 'casadi', 'fmpy') "
            "if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.strip()
    assert out == "[]", out
