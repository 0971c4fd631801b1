"""ctrlnb.tools.execute.normalize: re-executing an unchanged notebook must write the same file."""

from __future__ import annotations

import re
import uuid

import nbformat

from ctrlnb.tools.execute import WIDGET_VIEW, normalize


def _animation_html(anim_id: str) -> str:
    # the shape of matplotlib's to_jshtml: the id after "anim" and after other element names
    return (f'<img id="_anim_img{anim_id}"><input id="_anim_slider{anim_id}">'
            f'<button onclick="anim{anim_id}.play()"></button>'
            f"<script>var anim{anim_id} = new Animation('_anim_img{anim_id}');</script>")


def _notebook(*ids: str) -> nbformat.NotebookNode:
    cells = [nbformat.v4.new_code_cell("anim")]
    cells[0].outputs = [nbformat.v4.new_output("display_data", {"text/html": _animation_html(i)})
                        for i in ids]
    return nbformat.v4.new_notebook(cells=cells)


def test_animation_ids_are_deterministic_and_distinct():
    first = normalize(_notebook(uuid.uuid4().hex, uuid.uuid4().hex), "08-x.ipynb")
    second = normalize(_notebook(uuid.uuid4().hex, uuid.uuid4().hex), "08-x.ipynb")
    html = [o.data["text/html"] for o in first.cells[0].outputs]
    assert html == [o.data["text/html"] for o in second.cells[0].outputs]
    ids = [set(re.findall(r"(?<=anim)[0-9a-f]{32}", h)) for h in html]
    assert all(len(i) == 1 for i in ids) and ids[0] != ids[1]
    # every occurrence of an id was replaced, not only the ones after "anim"
    assert all(len(re.findall(next(iter(i)), h)) == 5 for i, h in zip(ids, html, strict=True))


def test_widget_views_dropped_streams_joined_state_removed():
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("x")])
    nb.metadata["widgets"] = {"state": {}}
    nb.cells[0].metadata["execution"] = {"iopub.status.busy": "2026-01-01T00:00:00Z"}
    nb.cells[0].outputs = [
        nbformat.v4.new_output("stream", name="stdout", text="x = "),
        nbformat.v4.new_output("stream", name="stdout", text="1\n"),
        nbformat.v4.new_output("stream", name="stderr", text="warning\n"),
        nbformat.v4.new_output("display_data", {WIDGET_VIEW: {"model_id": "abc"}}),
    ]
    out = normalize(nb)
    assert "widgets" not in out.metadata and "execution" not in out.cells[0].metadata
    assert [(o.name, o.text) for o in out.cells[0].outputs] == [
        ("stdout", "x = 1\n"), ("stderr", "warning\n")]


def test_execute_runs_an_encrypted_kernel_without_the_tcp_warning(tmp_path, capfd):
    # ipykernel warns on every start over plain TCP; the tool asks for CurveZMQ when it can
    import zmq

    from ctrlnb.tools.execute import execute_notebook

    path = tmp_path / "01-tiny.ipynb"
    nbformat.write(nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("print(6 * 7)")]),
                   path)
    execute_notebook(path, timeout=60)
    assert nbformat.read(path, as_version=4).cells[0].outputs[0]["text"] == "42\n"
    if zmq.has("curve"):
        assert "without encryption" not in capfd.readouterr().err


def test_the_kernel_imports_this_checkouts_ctrlnb(tmp_path, monkeypatch):
    # a copied checkout whose venv's editable install points at the original: its kernels
    # imported the original's ctrlnb, and a new function "did not exist" (instructor review)
    from ctrlnb.tools.execute import execute_notebook

    decoy = tmp_path / "elsewhere" / "ctrlnb"
    decoy.mkdir(parents=True)
    (decoy / "__init__.py").write_text('WHERE = "another copy"\n')
    monkeypatch.setenv("PYTHONPATH", str(decoy.parent))        # found before site-packages
    path = tmp_path / "01-which.ipynb"
    nbformat.write(nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(
        'import ctrlnb; print(getattr(ctrlnb, "WHERE", "this checkout"))')]), path)
    execute_notebook(path, timeout=60)
    assert nbformat.read(path, as_version=4).cells[0].outputs[0]["text"] == "this checkout\n"


def test_an_installed_ctrlnb_leaves_pythonpath_alone(tmp_path):
    # only a checkout's folder goes first: site-packages on PYTHONPATH would come before the
    # standard library (review)
    import importlib.util
    import os
    import shutil
    from pathlib import Path

    import ctrlnb.tools

    installed = tmp_path / "site-packages" / "ctrlnb" / "tools"
    installed.mkdir(parents=True)
    shutil.copy(Path(ctrlnb.tools.__file__), installed / "__init__.py")
    spec = importlib.util.spec_from_file_location("installed_tools", installed / "__init__.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    assert module.kernel_env({"PYTHONPATH": "/x"}) == {"PYTHONPATH": "/x"}
    checkout = ctrlnb.tools.kernel_env({"PYTHONPATH": "/x"})["PYTHONPATH"]
    first, rest = checkout.split(os.pathsep, 1)
    assert rest == "/x" and Path(first, "pyproject.toml").is_file()


def test_clean_drops_the_widget_state_and_the_command_line_reports_a_failing_cell(tmp_path,
                                                                               capsys):
    # saved widget state would show views of models that no kernel holds; a failing cell
    # stops the run with exit status 1 (make notebooks must fail), naming the notebook
    from ctrlnb.tools.execute import clean, main

    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("1 / 0")])
    nb.metadata["widgets"] = {"state": {}}
    assert "widgets" not in clean(nb).metadata
    path = tmp_path / "01-fails.ipynb"
    nbformat.write(nb, path)
    assert main([str(path), "--timeout", "60"]) == 1
    captured = capsys.readouterr()
    assert "FAILED" in captured.out
    assert "01-fails.ipynb: a cell raised an error" in captured.err
    assert "ZeroDivisionError" in captured.err
