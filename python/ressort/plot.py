"""``ressort plot OUT``: PNG plots of a bake's ``report.json`` — energy, largest stretch, lowest point and the
step statistics of every frame over time (matplotlib, Agg backend)."""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ressort.bake import read_json, require_folder
from ressort.errors import BakeError, ExportError

# report.json frame keys → series names (a key missing from a frame, or null, reads as NaN)
FIELDS = {
    "frame": "frame",
    "time": "time",
    "kinetic_energy": "kinetic",
    "potential_energy": "potential",
    "energy": "total",
    "max_stretch": "max_stretch",
    "min_volume_ratio": "min_volume_ratio",
    "min_height": "min_height",
    "steps_accepted": "steps_accepted",
    "steps_rejected": "steps_rejected",
    "function_evaluations": "function_evaluations",
    "cg_iterations": "cg_iterations",
    "rigid_contacts": "rigid_contacts",
    "max_contact_impulse": "max_contact_impulse",
}


@dataclass
class PlotResult:
    files: dict[str, Path]  # plot name → PNG
    series: dict[str, np.ndarray]  # what was plotted, by series name (FIELDS' values)
    skipped: dict[str, str] = field(default_factory=dict)  # plot name → why it was not drawn


def load_report(bake: Path) -> dict:
    """``bake/report.json`` as a dict; a BakeError that names the file when it is missing or malformed."""
    path = Path(bake) / "report.json"
    require_folder(Path(bake))
    report = read_json(path, f"{path}: no report (ressort run writes it when a bake ends; run or resume the bake)")
    frames = report.get("frames") if isinstance(report, dict) else None
    if not isinstance(frames, list) or not frames:
        raise BakeError(f'{path}: malformed report: no "frames" list of per-frame figures')
    for k, entry in enumerate(frames):
        if not isinstance(entry, dict) or not isinstance(entry.get("time"), int | float):
            raise BakeError(f'{path}: malformed report: frames[{k}] has no "time"')
    return report


def series(report: dict) -> dict[str, np.ndarray]:
    """The report's per-frame figures as float64 arrays, one per FIELDS name, in frame order."""

    def value(entry: dict, key: str) -> float:
        v = entry.get(key)
        return float(v) if isinstance(v, int | float) and not isinstance(v, bool) else np.nan

    frames = report["frames"]
    return {name: np.array([value(f, key) for f in frames], dtype=np.float64) for key, name in FIELDS.items()}


def _has(data: dict[str, np.ndarray], *names: str) -> bool:
    return any(np.isfinite(data[n]).any() for n in names)


def figures(data: dict[str, np.ndarray], title: str = "") -> tuple[dict, dict[str, str]]:
    """Figures by plot name (``energy``, ``stretch``, ``height``, ``steps``, and ``contacts`` for scenes whose rigid
    bodies touch) and the plots left out, with why.
    Each line's data is exactly a series of ``data`` against ``data["time"]``."""
    import matplotlib

    matplotlib.use("Agg", force=True)
    from matplotlib.figure import Figure

    t = data["time"]
    out: dict = {}
    skipped: dict[str, str] = {}
    suffix = f" — {title}" if title else ""

    def over_time(ylabel: str, name: str):
        """A figure of one axes against time, titled, gridded."""
        fig = Figure(figsize=(8, 4.5), dpi=100)
        ax = fig.add_subplot()
        ax.set(xlabel="time [s]", ylabel=ylabel, title=name + suffix)
        ax.grid(alpha=0.3)
        return fig, ax

    if _has(data, "kinetic", "potential", "total"):
        fig, ax = over_time("energy [J]", "Energy")
        for name, label in (("kinetic", "kinetic"), ("potential", "potential"), ("total", "total")):
            ax.plot(t, data[name], label=label, linewidth=2.0 if name == "total" else 1.2)
        ax.legend()
        out["energy"] = fig
    else:
        skipped["energy"] = "the report has no energy (the scene's models have none)"
    if _has(data, "max_stretch"):
        fig, ax = over_time("max stretch [×]", "Largest stretch")
        ax.plot(t, data["max_stretch"], color="tab:red", label="largest spring length / rest length")
        ax.axhline(1.0, color="0.5", linewidth=0.8, linestyle="--")
        ax.legend()
        out["stretch"] = fig
    else:
        skipped["stretch"] = "the scene has no springs"
    if _has(data, "min_volume_ratio"):
        fig, ax = over_time("J", "Smallest tet volume ratio")
        ax.plot(t, data["min_volume_ratio"], color="tab:olive", label="smallest tet volume / rest volume")
        ax.axhline(1.0, color="0.5", linewidth=0.8, linestyle="--")
        ax.axhline(0.0, color="tab:red", linewidth=0.8, linestyle=":")
        ax.legend()
        out["volume"] = fig
    else:
        skipped["volume"] = "the scene has no soft bodies"
    if _has(data, "min_height"):
        fig, ax = over_time("y [m]", "Lowest point")
        ax.plot(t, data["min_height"], color="tab:green", label="lowest point (y)")
        ax.legend()
        out["height"] = fig
    if np.nan_to_num(data["rigid_contacts"]).any():
        fig = Figure(figsize=(8, 6), dpi=100)
        axes = fig.subplots(2, 1, sharex=True)
        axes[0].plot(t, data["rigid_contacts"], drawstyle="steps-mid", color="tab:brown", label="contact points")
        axes[0].set(ylabel="contact points", title="Rigid contacts" + suffix)
        axes[1].plot(t, data["max_contact_impulse"], color="tab:gray", label="largest normal impulse")
        axes[1].set(ylabel="impulse [N·s]", xlabel="time [s]")
        for ax in axes:
            ax.grid(alpha=0.3)
            ax.legend()
        fig.tight_layout()
        out["contacts"] = fig
    fig = Figure(figsize=(8, 7.5), dpi=100)
    axes = fig.subplots(3, 1, sharex=True)
    axes[0].plot(t, data["steps_accepted"], drawstyle="steps-mid", label="accepted")
    axes[0].plot(t, data["steps_rejected"], drawstyle="steps-mid", label="rejected", color="tab:red")
    axes[0].set(ylabel="steps / frame", title="Steps per frame" + suffix)
    axes[0].legend()
    axes[1].plot(t, data["function_evaluations"], drawstyle="steps-mid", color="tab:purple", label="evaluations")
    axes[1].set(ylabel="f evaluations / frame")
    axes[2].plot(t, data["cg_iterations"], drawstyle="steps-mid", color="tab:orange", label="CG iterations")
    axes[2].set(ylabel="CG iterations / frame", xlabel="time [s]")
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.tight_layout()
    out["steps"] = fig
    return out, skipped


def default_output(bake: Path) -> Path:
    """``OUT-plots`` beside the bake (a bake folder holds only what ressort run writes)."""
    bake = Path(bake)
    return bake.parent / f"{bake.name or bake.resolve().name}-plots"


def plot(bake: Path, out: Path | None = None) -> PlotResult:
    """Writes ``<plot>.png`` for every figure into ``out`` (default: ``OUT-plots``), each atomically."""
    report = load_report(bake)
    data = series(report)
    out = Path(out) if out is not None else default_output(Path(bake))
    if not out.parent.is_dir() and str(out.parent):
        raise ExportError(f"{out}: cannot write: the folder {out.parent} does not exist")
    if out.exists() and not out.is_dir():
        raise ExportError(f"{out}: cannot write plots: a file of that name exists")
    try:
        out.mkdir(exist_ok=True)
    except OSError as error:
        raise ExportError(f"{out}: cannot write ({error.strerror or error})") from None
    title = f"{Path(bake).resolve().name}, {report.get('integrator', '')}".rstrip(", ")
    figs, skipped = figures(data, title)
    files = {}
    for name, fig in figs.items():
        path = out / f"{name}.png"
        temp = out / f".{name}.tmp-{os.getpid()}.png"
        try:
            fig.savefig(temp)
            os.replace(temp, path)
        except OSError as error:
            temp.unlink(missing_ok=True)
            raise ExportError(f"{path}: cannot write ({error.strerror or error})") from None
        files[name] = path
    return PlotResult(files, data, skipped)


def main(bake: Path, out: Path | None = None, quiet: bool = False) -> int:
    """``ressort plot``: the PNGs and where they are."""
    result = plot(bake, out)
    if not quiet:
        folder = next(iter(result.files.values())).parent
        print(f"{len(result.files)} plots of {bake}/report.json in {folder}/")
        for path in result.files.values():
            print(f"  {path}")
        for name, why in result.skipped.items():
            print(f"  (no {name}.png: {why})")
    return 0
