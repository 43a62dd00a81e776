"""grainflow.plots: one function per figure of the paper, drawn from our files.

``FIGURES`` maps each figure name (the workflow's FIGURES list) to the function
that draws it from a :class:`~grainflow.plots.data.FigureInputs`;
:func:`render` loads the files, draws and writes ``<name>.png`` and ``.pdf``.
"""

from grainflow.plots import deep, geometry, thin
from grainflow.plots.data import FigureInputs, load_inputs
from grainflow.plots.style import FigureResult, read_png_info, save_figure

#: figure name -> drawing function (FigureInputs -> FigureResult)
FIGURES = {
    "geometry_thin": geometry.plot_geometry_thin,
    "geometry_deep": geometry.plot_geometry_deep,
    "hysteresis": thin.plot_hysteresis,
    "rho_vs_delta": thin.plot_rho_vs_delta,
    "nu_T_vs_rho": thin.plot_nu_T_vs_rho,
    "relaxation": thin.plot_relaxation,
    "shear_vs_delta": thin.plot_shear_vs_delta,
    "q_thin": thin.plot_q_thin,
    "diagonal_stress": thin.plot_diagonal_stress,
    "viscosity_thin": thin.plot_viscosity_thin,
    "gnu_thin": thin.plot_gnu_thin,
    "temperature": thin.plot_temperature,
    "deep_profiles": deep.plot_deep_profiles,
    "deep_stress": deep.plot_deep_stress,
    "q_deep": deep.plot_q_deep,
    "deep_rates": deep.plot_deep_rates,
    "deep_viscosity": deep.plot_deep_viscosity,
    "gnu_deep": deep.plot_gnu_deep,
    "continuum_profiles": deep.plot_continuum_profiles,
}


def render(name, out, reduced=(), fits=(), continuum=(), trajectories=(), expected=None, metadata=None):
    """Draw figure ``name`` from the given files and write ``out`` (.png) and the PDF beside it.

    name: a key of FIGURES; out: PNG path; reduced/fits/continuum/trajectories:
    input paths (interfaces.md sections 2-4); expected: {"pressures", "runs"} the
    preset asked for; metadata: stored in the files (code hash, preset).
    Returns the FigureResult (figure closed).
    """
    if name not in FIGURES:
        raise ValueError(f"figure name {name!r} is not one of: {', '.join(FIGURES)}")
    inp = load_inputs(reduced, fits, continuum, trajectories, expected)
    result = FIGURES[name](inp)
    save_figure(result, out, {"figure": name, "inputs": inp.sources, **(metadata or {})})
    return result


__all__ = ["FIGURES", "FigureInputs", "FigureResult", "load_inputs", "read_png_info", "render", "save_figure"]
