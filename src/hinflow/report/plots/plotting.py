"""Shared helpers of the hinflow plotting scripts (imported from the scripts' own directory)."""
import matplotlib.pyplot as plt
import numpy as np


def cplx(a):
    """Complex data from HDF5: h5py maps the compound {r, i} to complex itself; accept both."""
    return a if np.iscomplexobj(a) else a["r"] + 1j * a["i"]


def save(fig, path, rev=None):
    """Stamps the git revision (when given) in the corner, lays out, writes the PNG, closes the figure."""
    if rev is not None:
        if isinstance(rev, bytes):
            rev = rev.decode()
        fig.text(0.99, 0.005, f"hinflow git {rev}", ha="right", va="bottom", fontsize=6, color="0.5")
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
