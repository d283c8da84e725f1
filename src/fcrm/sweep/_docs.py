"""What the docstrings of fcrm.sweep share, worded once (`doc` fills the ``%(key)s`` lines)."""

from fcrm._docfill import docfill

doc = docfill(
    # Examples: the smallest sweep, f1 of the bare arm and of a 100 g payload
    two_payloads=('>>> import tempfile\n'
                  '>>> from fcrm.sweep import parse_spec, run_sweep\n'
                  '>>> spec = parse_spec({"axes": {"payload.mass": [0.0, 0.1]},\n'
                  '...                    "quantity": {"name": "natural_frequencies", '
                  '"modes": 1}})'),
    # Examples: that sweep run serially into a fresh store
    ran=('>>> tmp = tempfile.mkdtemp()\n'
         '>>> res = run_sweep(spec, tmp + "/f.zarr", executor="serial", progress=False)'),
    # what parse_spec and load_spec return and raise
    spec_returns=("Returns\n-------\nSweepSpec\n    The validated sweep.\n\n"
                  "Raises\n------\nFcrmInputError\n    One line naming the key and the "
                  "constraint."),
)
