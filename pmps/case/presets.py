"""The presets of ``scheme.preset``: the coherent starting points of a case.

Each preset gives, section by section, values for keys whose default is None; a key the
case file gives (or a rule derives) wins.  The keys named here must be declared with
default None in :mod:`.schema`.
"""

# the paper's scheme (single layer, step+relax, two-radius rule, Wendland) with the
# changes docs/schemes.md measured: corrected gradient, near-surface wall rule, shifting,
# re_lap 3.1
_IMPROVED = {
    "scheme": dict(kernel="wendland", wall_model="single_layer", source="step+relax",
                   relaxation=1.0, surface_rule="two_radius", regularisation="shifting",
                   clamp_negative=False, collision=False, gradient="corrected",
                   wall_surface="near_surface", re_lap=3.1, wall_pressure="corners",
                   surface_gradient="full", surface_depth=0.0, artificial_viscosity=0.0),
    "time": dict(courant=0.6),
}

PRESETS = {
    "improved": _IMPROVED,
    # the improved scheme for water that comes to rest (a still tank): no shifting, whose
    # standing shifts at the surface and the floor keep the water moving; the free-surface
    # rows' dP/dn fitted along their normal, the surface half a spacing above them; a
    # viscosity at the particle scale against the rest state's growing modes
    # (docs/validation.md, "Still tank")
    "still_water": {
        "scheme": dict(_IMPROVED["scheme"], regularisation="none",
                       surface_gradient="normal_fit", surface_depth=0.5,
                       artificial_viscosity=0.3),
        "time": dict(_IMPROVED["time"]),
    },
    # Koshizuka & Oka (1996) with the safeguards of method.md section 8
    "original": {
        "scheme": dict(kernel="mps", wall_model="dummy", source="original", relaxation=0.2,
                       surface_rule="single", regularisation="none", clamp_negative=True,
                       collision=True, gradient="original", wall_surface="density",
                       re_lap=4.0, wall_pressure="ppe", surface_gradient="full",
                       surface_depth=0.0, artificial_viscosity=0.0),
        "time": dict(courant=0.4),
    },
}


def preset_values(section: str, name: str) -> dict:
    """preset -> value of key ``section.name``, for the presets that give it."""
    return {p: v[section][name] for p, v in PRESETS.items() if name in v.get(section, {})}
