"""bench.trees refuses what it cannot time in one line, before it starts any sweep."""

import pytest

from bench.trees import checkout, main


@pytest.mark.parametrize("argv, message", [
    (["--rounds", "0", ".", "."], "argument --rounds: invalid choice"),
    (["--rounds", "21", ".", "."], "argument --rounds: invalid choice"),
    (["--rtol", "1e-6", ".", "."], "--rtol and --atol go together"),
    (["--atol", "1e-8", ".", "."], "--rtol and --atol go together"),
    (["--rtol=-1e-6", "--atol", "1e-8", ".", "."], "allowed range (0, 1) each"),
    (["--rtol", "1e-6", "--atol", "0", ".", "."], "allowed range (0, 1) each"),
])
def test_bad_options_are_one_line(argv, message, capsys):
    with pytest.raises(SystemExit) as err:
        main(argv)
    assert err.value.code == 2
    lines = [s for s in capsys.readouterr().err.splitlines() if "error:" in s]
    assert len(lines) == 1 and message in lines[0]


def test_a_tree_without_its_bench_or_venv_is_named(tmp_path):
    (tmp_path / "bench").mkdir()
    (tmp_path / "bench" / "run.py").write_text("")
    for tree in (tmp_path / "missing", tmp_path):        # no bench/run.py; no .venv
        with pytest.raises(SystemExit) as err:
            checkout(str(tree))
        msg = str(err.value.code)
        assert msg == f"bench.trees: {tree.resolve()} needs bench/run.py and .venv " \
                      "(make setup there)"
    with pytest.raises(SystemExit, match="needs bench/run.py"):
        main([str(tmp_path / "missing"), str(tmp_path)])
