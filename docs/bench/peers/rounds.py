"""Three rounds of sphere-720p warm frames: shade, VTK, pygfx, each a fresh process, in turn.

Run from the repository root after `cargo build --release`, with a venv holding vtk==9.7.*,
pygfx==0.17.* and numpy: `PEERS_PYTHON=venv/bin/python python3 docs/bench/peers/rounds.py`.
Writes rounds.json to the current folder.
"""
import subprocess, json, os
here = os.path.dirname(os.path.abspath(__file__))
env = dict(os.environ, VTK_DEFAULT_OPENGL_WINDOW="vtkEGLRenderWindow")
py = os.environ.get("PEERS_PYTHON", "python3")
rows = []
for r in range(1, 4):
    row = {"round": r}
    out = subprocess.run([os.environ.get("SHADE", "target/release/shade"), "bench", "assets/bench/sphere-720p.toml",
                          "--cold-runs", "0", "--frames", "30", "--json"], capture_output=True, text=True, check=True).stdout
    row["shade"] = json.loads(out)["scenes"][0]["warm_ms"]
    for name, script in (("vtk", "vtk_bench.py"), ("pygfx", "pygfx_bench.py")):
        out = subprocess.run([py, os.path.join(here, script)], capture_output=True, text=True, check=True, env=env).stdout
        row[name] = json.loads(out.strip().splitlines()[-1])["warm_ms"]
    row["vtk/shade"] = row["vtk"] / row["shade"]; row["pygfx/shade"] = row["pygfx"] / row["shade"]
    row["load1"] = os.getloadavg()[0]
    print(json.dumps(row), flush=True); rows.append(row)
json.dump(rows, open("rounds.json", "w"), indent=1)
