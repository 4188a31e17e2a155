"""Compile the C modal wheel (modal_wheel.c) into an FMI 2.0 Model-Exchange FMU (for the tests).

    build_c_wheel(definition_yaml, out_dir) -> path of modal_wheel_c.fmu

Its variables have their own names and units: inputs Fx, Fy, Fz [kN], Mz [kN.m]; outputs vx, vy,
vz [mm/s], wz [rad/s], uz [mm]; the modes come from the definition (resources/modes.txt).
"""

from __future__ import annotations

import shutil
import subprocess
import tempfile
import uuid
import zipfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
IDENT = "modal_wheel_c"


def _model_description(n: int, feedthrough: bool = False) -> str:
    vars_, k = [], 0
    units = {"kN": 'kg="1" m="1" s="-2" factor="1000"', "kN.m": 'kg="1" m="2" s="-2" factor="1000"',
             "mm/s": 'm="1" s="-1" factor="0.001"', "mm": 'm="1" factor="0.001"', "rad/s": 'rad="1" s="-1"'}
    for name, unit in (("Fx", "kN"), ("Fy", "kN"), ("Fz", "kN"), ("Mz", "kN.m")):
        vars_.append(f'<ScalarVariable name="{name}" valueReference="{k}" causality="input" variability="continuous">'
                     f'<Real unit="{unit}" start="0"/></ScalarVariable>')
        k += 1
    for name, unit in (("vx", "mm/s"), ("vy", "mm/s"), ("vz", "mm/s"), ("wz", "rad/s"), ("uz", "mm")):
        vars_.append(f'<ScalarVariable name="{name}" valueReference="{k}" causality="output" variability="continuous"'
                     f' initial="calculated"><Real unit="{unit}"/></ScalarVariable>')
        k += 1
    vars_.append('<ScalarVariable name="fault" valueReference="9" causality="parameter" variability="fixed" '
                 'initial="exact"><Integer start="0"/></ScalarVariable>')
    vars_.append('<ScalarVariable name="fault_time" valueReference="10" causality="parameter" variability="fixed" '
                 'initial="exact"><Real start="0.005"/></ScalarVariable>')
    first_state = len(vars_) + 1                      # 1-based index of the first state
    for i in range(n):
        vars_.append(f'<ScalarVariable name="qdot[{i + 1}]" valueReference="{11 + i}" causality="local" '
                     f'variability="continuous" initial="exact"><Real start="0"/></ScalarVariable>')
    for i in range(n):
        vars_.append(f'<ScalarVariable name="q[{i + 1}]" valueReference="{11 + n + i}" causality="local" '
                     f'variability="continuous" initial="exact"><Real start="0"/></ScalarVariable>')
    first_der = len(vars_) + 1
    for i in range(2 * n):
        vars_.append(f'<ScalarVariable name="der(x[{i + 1}])" valueReference="{11 + 2 * n + i}" causality="local" '
                     f'variability="continuous"><Real derivative="{first_state + i}"/></ScalarVariable>')
    vel = " ".join(str(first_state + i) for i in range(n))
    disp = " ".join(str(first_state + n + i) for i in range(n))
    inputs = "1 2 3 4"
    extra = f" {inputs}" if feedthrough else ""
    outs = "".join(f'<Unknown index="{5 + j}" dependencies="{vel if j < 4 else disp}{extra}"/>' for j in range(5))
    ders = "".join(f'<Unknown index="{first_der + i}" dependencies="{first_state + i} {first_state + n + i} {inputs}"/>'
                   for i in range(n))
    ders += "".join(f'<Unknown index="{first_der + n + i}" dependencies="{first_state + i}"/>' for i in range(n))
    unit_xml = "".join(f'<Unit name="{u}"><BaseUnit {b}/></Unit>' for u, b in units.items())
    return (f'<?xml version="1.0" encoding="UTF-8"?>\n<fmiModelDescription fmiVersion="2.0" modelName="{IDENT}" '
            f'guid="{{{uuid.uuid4()}}}" generationTool="tests/fmu_sources/c_wheel" numberOfEventIndicators="0" '
            f'variableNamingConvention="structured">'
            f'<ModelExchange modelIdentifier="{IDENT}"/><UnitDefinitions>{unit_xml}</UnitDefinitions>'
            f'<ModelVariables>{"".join(vars_)}</ModelVariables>'
            f'<ModelStructure><Outputs>{outs}</Outputs><Derivatives>{ders}</Derivatives>'
            f'<InitialUnknowns>{outs + ders}</InitialUnknowns></ModelStructure>'
            f'</fmiModelDescription>\n')


def build_c_wheel(definition, out_dir, escape_entry: bool = False, negative_damping: bool = False,
                  feedthrough: bool = False, name: str | None = None) -> Path:
    import fmpy

    from components.definitions import load_structure

    w = load_structure(definition)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as td:
        td = Path(td)
        lib = td / f"{IDENT}.so"
        headers = Path(fmpy.__file__).parent / "c-code"
        subprocess.run(["gcc", "-shared", "-fPIC", "-O2", f"-I{headers}", str(HERE / "modal_wheel.c"), "-o", str(lib),
                        "-lm"], check=True, capture_output=True)
        modes = [str(w.n_modes)]
        for i in range(w.n_modes):
            zeta = -w.damping_ratio[i] if negative_damping else w.damping_ratio[i]
            modes.append(" ".join(repr(float(v)) for v in (w.frequency_hz[i], zeta, w.modal_mass_kg[i],
                                                          *w.modeshape[:, i])))
        path = out_dir / f"{name or IDENT}.fmu"
        with zipfile.ZipFile(path, "w") as z:
            z.writestr("modelDescription.xml", _model_description(w.n_modes, feedthrough))
            z.write(lib, f"binaries/linux64/{IDENT}.so")
            z.writestr("resources/modes.txt", "\n".join(modes) + "\n")
            if escape_entry:
                z.writestr("../escaped.txt", "this entry leaves the FMU's folder")
    shutil.rmtree(td, ignore_errors=True)
    return path
