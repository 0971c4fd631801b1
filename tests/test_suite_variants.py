"""benchmarks/suite_variants.py: where the injected cells go, and its argument checks."""

from __future__ import annotations

import nbformat
import pytest

from benchmarks import suite_variants


@pytest.fixture
def notebook(tmp_path):
    nb = nbformat.v4.new_notebook(cells=[
        nbformat.v4.new_markdown_cell("# Title"),
        nbformat.v4.new_code_cell("import ctrlnb"),
        nbformat.v4.new_code_cell("x = 1"),
    ])
    path = tmp_path / "01-sample.ipynb"
    nbformat.write(nb, path)
    return path


def test_variant_cells_surround_the_first_code_cell(notebook):
    nb = suite_variants._variant(notebook, "before()", "after()")
    assert [c.source for c in nb.cells] == ["# Title", "before()", "import ctrlnb", "after()",
                                           "x = 1"]
    assert nbformat.read(notebook, as_version=4).cells[1].source == "import ctrlnb"  # untouched


def test_unchanged_variant_adds_nothing(notebook):
    nb = suite_variants._variant(notebook, *suite_variants.VARIANTS["unchanged"])
    assert [c.source for c in nb.cells] == ["# Title", "import ctrlnb", "x = 1"]


@pytest.mark.parametrize("argv", [["no-such-variant"], ["--rounds", "0"]])
def test_bad_arguments_are_refused(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        suite_variants.main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "unknown variant" in err or "--rounds must be at least 1" in err


def test_the_redraw_benchmark_names_an_explorer_that_does_not_import(monkeypatch, tmp_path):
    # a broken explorer must fail the benchmark, not leave its row out of the table
    from benchmarks import bench_notebooks
    from ctrlnb import explorers

    (tmp_path / "broken_explorer_for_bench.py").write_text("import no_such_module_anywhere\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setitem(explorers.REGISTRY, "02-regulator",
                        "broken_explorer_for_bench:explorer")
    with pytest.raises(ModuleNotFoundError, match="no_such_module_anywhere"):
        bench_notebooks._explorer_factories()
