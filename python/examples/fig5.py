"""Fig. 5 of the paper in ten lines: |G_uz(0.22j, x - x0)| and its phase along x, with the
Orr-Sommerfeld growth 1.08 per 2 pi. Run: PYTHONPATH=build/python /usr/bin/python3 python/examples/fig5.py"""
import matplotlib; matplotlib.use("Agg")
import matplotlib.pyplot as plt, numpy as np
import hinflow

fr = hinflow.freqresp("examples/paper.toml", omega=[0.22])
ts = hinflow.os(re=1e4, omega=0.22)
fig, (a, b) = plt.subplots(2, 1, sharex=True)
a.semilogy(fr.x / np.pi, abs(fr.G[0]), label=f"linear model; OS growth {ts['growth_per_2pi']:.3f} per 2 pi"), a.legend()
b.plot(fr.x / np.pi, np.degrees(np.unwrap(np.angle(fr.G[0])))), b.set_xlabel("(x - x0) / pi"), b.set_ylabel("phase (deg)")
a.set_ylabel("|G_uz(0.22j, x - x0)|"), fig.tight_layout(), fig.savefig("fig5_from_python.png", dpi=120); print("wrote fig5_from_python.png")
