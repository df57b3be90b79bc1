"""Makes fk_input.npy and fk_output.npy: the peer's f-k migration (../shared/peers/peers.py,
`fk_migration` with scipy map_coordinates, the workload `fk`) of the peer's own synthetic confocal
transient at a small size (64 bins of 160 ps, 16 x 16 wall points, half-width 0.5 m).

Run with the peers' venv:  $PY make_fk_fixture.py [path/to/shared/peers]
Layouts are the peer's: (time, y, x), float64, C order.
"""
import sys
from pathlib import Path

import numpy as np

peers = Path(sys.argv[1] if len(sys.argv) > 1 else Path(__file__).parents[4] / "shared" / "peers")
sys.path.insert(0, str(peers.resolve()))
import peers as p  # noqa: E402

M, N, WIDTH, BIN = 64, 16, 0.5, 160e-12
data = p.fk_synth(M=M, N=N, width=WIDTH, bin_res=BIN)
vol = p.fk_migration(data, WIDTH, BIN, "map_coordinates")
out = Path(__file__).parent
np.save(out / "fk_input.npy", data)
np.save(out / "fk_output.npy", vol)
print("input", data.shape, data.sum(), "output", vol.shape, vol.max())
