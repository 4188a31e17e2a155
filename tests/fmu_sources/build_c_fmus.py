"""FMUs that are not wheels, for the conformance check: FMPy's own FMI 3.0 template model (generated
by fmpy.template, Co-Simulation only, compiled here with gcc), optionally relabelled as Model
Exchange (its binary then lacks the Model-Exchange functions), and broken archives."""

from __future__ import annotations

import re
import subprocess
import tempfile
import zipfile
from pathlib import Path


def build_fmpy_template(out_dir, claim_model_exchange: bool = False) -> Path:
    import fmpy
    from fmpy.template import create_fmu, generate_model_description

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as td:
        td = Path(td)
        create_fmu(generate_model_description(n_parameters=2, n_inputs=3, n_outputs=3, n_states=2),
                   td / "source.fmu")
        tree = td / "tree"
        with zipfile.ZipFile(td / "source.fmu") as z:
            z.extractall(tree)
        lib = tree / "binaries" / "x86_64-linux" / "model.so"
        lib.parent.mkdir(parents=True)
        subprocess.run(["gcc", "-shared", "-fPIC", "-O2", f"-I{Path(fmpy.__file__).parent / 'c-code'}",
                        str(tree / "sources" / "model.c"), "-o", str(lib)], check=True, capture_output=True)
        if claim_model_exchange:
            md = tree / "modelDescription.xml"
            md.write_text(re.sub(r"(<CoSimulation[^>]*>)", r'<ModelExchange modelIdentifier="model"/>\1',
                                 md.read_text(), count=1))
        path = out_dir / ("fmpy_template_claims_me.fmu" if claim_model_exchange else "fmpy_template.fmu")
        with zipfile.ZipFile(path, "w") as z:
            for p in sorted(tree.rglob("*")):
                if p.is_file():
                    z.write(p, p.relative_to(tree).as_posix())
    return path


def broken_archives(out_dir) -> dict:
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    text = out_dir / "not_a_zip.fmu"
    text.write_text("this is not an FMU\n")
    empty = out_dir / "no_model_description.fmu"
    with zipfile.ZipFile(empty, "w") as z:
        z.writestr("documentation/index.html", "<p>nothing else</p>")
    return {"not_a_zip": text, "no_model_description": empty, "missing": out_dir / "no_such_file.fmu"}
