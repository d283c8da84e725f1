"""`fcrm design` on the sweep executors: the evaluations of a generation, of the first look and
the verifications in worker processes or on a Dask cluster give the serial run's result."""

import pytest
from test_design_pareto import SPEC  # the same 2-variable, 2-objective problem

import fcrm.cli
from fcrm.design import optimise_design, parse_design_spec


def _plain(res):
    out = res.to_dict()
    out.pop("elapsed_s")
    return out


class _Reversed:
    """An executor that hands the results back in the reverse order (as a cluster may)."""

    name, n_workers = "reversed", 2

    def __enter__(self):
        self.entered = True
        return self

    def __exit__(self, *exc):
        return None

    def imap_unordered(self, fn, tasks):
        return reversed([fn(t) for t in tasks])


def test_results_in_any_order_give_the_serial_front():
    spec = parse_design_spec(SPEC)
    serial = optimise_design(spec, pop=6, gens=2)
    ex = _Reversed()
    par = optimise_design(spec, pop=6, gens=2, executor=ex)
    assert ex.entered and len(serial.designs) >= 2
    assert all(d["verified"] for d in serial.designs)
    assert _plain(par) == _plain(serial)


@pytest.mark.heavy
def test_worker_processes_give_the_serial_front():
    from fcrm.sweep.executors import ProcessExecutor

    spec = parse_design_spec(SPEC)
    serial = optimise_design(spec, pop=6, gens=2)
    par = optimise_design(spec, pop=6, gens=2, executor=ProcessExecutor(2))
    assert _plain(par) == _plain(serial)


@pytest.mark.heavy
def test_dask_local_cluster_gives_the_serial_result():
    from fcrm.sweep.executors import DaskExecutor

    spec = parse_design_spec({**SPEC, "objectives": {"minimise": ["mass"]}})
    serial = optimise_design(spec, first_look=16)
    par = optimise_design(spec, first_look=16, executor=DaskExecutor(n_workers=2))
    assert _plain(par) == _plain(serial)


@pytest.mark.parametrize("args,msg", [
    (["--workers", "2", "--dask-workers", "2"], "--workers: exclusive with --dask-workers"),
    (["--scheduler", "localhost:8786"], "--scheduler: expected an address like tcp://"),
    (["--workers", "0"], "--workers: must be >= 1"),
])
def test_executor_flags_exit_2_one_line(args, msg, tmp_path, capsys):
    p = tmp_path / "spec.toml"
    p.write_text('[variables]\n"beam.thickness" = [0.001, 0.01]\n'
                 '[requirements]\nmin_frequency_hz = 8.0\n')
    with pytest.raises(SystemExit) as exc:
        fcrm.cli.main(["design", str(p), *args])
    err = capsys.readouterr().err.strip()
    assert exc.value.code == 2 and len(err.splitlines()) == 1 and msg in err, err
