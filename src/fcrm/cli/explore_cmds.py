"""`fcrm explore`: the interactive explorer in the browser."""

from __future__ import annotations

from typing import Annotated

import typer

from fcrm.cli.app import app
from fcrm.cli.common import ConfigOpt, SetOpt, get_config, require


@app.command("explore")
def explore_cmd(
    config: ConfigOpt = None,
    set_: SetOpt = None,
    port: Annotated[int, typer.Option(help="TCP port (0: any free port).")] = 8765,
    host: Annotated[str, typer.Option(help="Address to bind; 0.0.0.0 exposes it.")] = "127.0.0.1",
) -> None:
    """Serve the explorer on http://HOST:PORT/ (opens nothing; Ctrl-C stops it)."""
    from fcrm.explore import create_server

    require(0 <= port <= 65535, f"--port: must be in 0..65535 (got {port})")
    cfg = get_config(config, set_)
    # the page opens at 1.2x mode 1's threshold unless the user chose the amplitude
    explicit = any(a.split("=", 1)[0].strip() == "excitation.axial_amplitude"
                   for a in set_ or [])
    if config is not None and not explicit:
        import tomllib

        explicit = "axial_amplitude" in tomllib.loads(config.read_text()).get("excitation", {})
    try:
        srv = create_server(cfg, host, port,
                            cfg.excitation.axial_amplitude if explicit else None)
    except OSError as exc:
        require(False, f"--port: cannot bind {host}:{port} ({exc.strerror})")
    h, p = srv.server_address[:2]
    typer.echo(f"fcrm explorer: http://{h}:{p}/", err=False)
    try:
        srv.serve_forever()
    except KeyboardInterrupt:
        pass
    finally:
        srv.server_close()
