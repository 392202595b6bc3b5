"""Named refractive indices: dielectrics (real) and conductors (complex, per RGB channel)."""

from __future__ import annotations

# Mitsuba's table of dielectric indices (at 589 nm, "Material names" in the dielectric BSDF's
# documentation), plus "glass" for the common round 1.5.
DIELECTRICS: dict[str, float] = {
    "vacuum": 1.0,
    "helium": 1.00004,
    "hydrogen": 1.00013,
    "air": 1.000277,
    "carbon dioxide": 1.00045,
    "water": 1.3330,
    "acetone": 1.36,
    "ethanol": 1.361,
    "carbon tetrachloride": 1.461,
    "glycerol": 1.4729,
    "benzene": 1.501,
    "silicone oil": 1.52045,
    "bromine": 1.661,
    "water ice": 1.31,
    "fused quartz": 1.458,
    "pyrex": 1.470,
    "acrylic glass": 1.49,
    "polypropylene": 1.49,
    "bk7": 1.5046,
    "sodium chloride": 1.544,
    "amber": 1.55,
    "pet": 1.5750,
    "diamond": 2.419,
    "glass": 1.5,
}

# Complex indices eta + i k in linear RGB: the measured spectra shipped with Mitsuba (Palik's
# Handbook of Optical Constants) integrated against the sRGB primaries, as tabulated in
# Tungsten's ComplexIorData.
CONDUCTORS: dict[str, tuple[tuple[float, float, float], tuple[float, float, float]]] = {
    "Ag": ((0.1552646489, 0.1167232965, 0.1383806959), (4.8283433224, 3.1222459278, 2.1469504455)),
    "Al": ((1.6574599595, 0.8803689579, 0.5212287346), (9.2238691996, 6.2695232477, 4.8370012281)),
    "Au": ((0.1431189557, 0.3749570432, 1.4424785571), (3.9831604247, 2.3857207478, 1.6032152899)),
    "Cu": ((0.2004376970, 0.9240334304, 1.1022119527), (3.9129485033, 2.4528477015, 2.1421879552)),
}

# Mitsuba's name for a perfect mirror (Fresnel factor 1).
PERFECT_MIRROR = "none"
