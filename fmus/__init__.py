"""The curve-squeal FMUs: pythonfmu3 scripts (wheel_fmu.py, rail_fmu.py, contact_fmu.py) and the
builder (``python -m fmus.builder`` or ``cosim fmus build``). The master never imports the scripts:
it loads the built FMUs as files through FMPy."""
