"""``tethersim vessel-fmu``: build a Vessel FMU for another hull.

    tethersim vessel-fmu --hull cylinder --radius 5 --draft 10 --output build/fmu/Cylinder.fmu
    tethersim vessel-fmu --mesh hull.stl --cog 0 0 1.2 --gyration 6 20 20 --aframe -30 0 5 \\
        --output build/fmu/MyShip.fmu
    tethersim vessel-fmu --hull box --length 12 --beam 5 --draft 1.5 \\
        --member 4,0,-1.5,4,0,-4,0.3,1.0 --output build/fmu/Workboat.fmu
    tethersim vessel-fmu --hull semisub --corners 3 --ring-radius 35 --panel-size 2.5 \\
        --output build/fmu/Semisub.fmu

The hull's hydrodynamic database is solved by capytaine at build time (cached in
build/cache, keyed by the hull settings) and bundled with its parameter defaults (mass,
G, radii of gyration, A-frame) in the FMU's resources; the FMU's model identifier stays
``Vessel``. Lengths in m, body frame (x forward, y port, z up, origin on the calm
waterline amidships). Defaults of options not given (:func:`hull_spec`): the Wigley is
the default support ship's; for the cylinder and the box, G at half draft (GM = BM > 0),
the radii of gyration of the homogeneous solid from keel to deck, and the sheave at the
stern (x = −radius or −length/2) on the centreline, 2 m above the deck; the semisub has
:func:`models.vessel.semisub.semisub`'s dimensions, G at 4/9 of the draft below the
waterline, radii of gyration 0.63, 0.63 and 0.74 × the ring radius R (8 m, 22, 22, 26 m
for the default 18 m draft and R = 35 m), the sheave at x = −R, 2 m above the deck, and
Morison drag on its columns and pontoons. These are assumed: the thesis describes its
triangular three-column platform but gives none of its particulars (they were
confidential), so the defaults stand for a mid-size drilling-class semi-submersible of
that layout (ring radius 35 m, 18 m operating draft), with G and radii of gyration of
the usual proportions for such a platform, not those of a measured model. Each
``--member x1,y1,z1,x2,y2,z2,D,Cd`` (repeatable) declares a slender member for Morison
drag (:mod:`models.vessel.morison`: end points in m, body frame, diameter D in m, drag
coefficient); they are stored with the parameter defaults, not in the database, so
changing them does not rerun capytaine.

Without ``--panel-size`` a parametric hull is meshed by the panel rule
(:mod:`models.vessel.panel_rule`: min(λ_min/5, a/n), λ_min the deep-water wavelength at
the last ``--omega``, a the hull's smallest horizontal feature, n = 10 for the cylinder
and the box, 6 for the Wigley; the semisub keeps 2.5 m). Every build estimates the error
of its mesh (:mod:`models.vessel.mesh_convergence`: the hull solved on two more meshes,
panel size × 1/√2 and × √2, the semisub's × √2 and × 2, a ``--mesh``'s every panel split
in 4, and a first-order extrapolation) in the coefficients at three frequencies and in the
heave, roll and pitch RAO on their resonances' flanks, prints it and bundles it as
resources/mesh_convergence.json and .txt; above 2 % it says "NOT within" (then give a
smaller ``--panel-size``, or a finer mesh). The diffraction force is extended
above the last frequency to ``--tail-omega`` (:mod:`models.vessel.hydrodb`).
"""
from __future__ import annotations

import argparse
import math
import zipfile
from pathlib import Path
from xml.etree import ElementTree

from fmu_src.build import build, vessel_resources
from harness.runs.results import check_output_file
from models.vessel import semisub
from models.vessel.hull_build import DEFAULT_SHIP, HullSpec, keyword_defaults
from models.vessel.panel_rule import KINDS

# hull → (option, the hull maker's keyword) of its shape options
_SHAPES = {"wigley": (("length", "length"), ("beam", "beam"), ("draft", "draft"), ("freeboard", "freeboard")),
           "cylinder": (("radius", "radius"), ("draft", "draft"), ("freeboard", "freeboard")),
           "box": (("length", "length"), ("beam", "beam"), ("draft", "draft"), ("freeboard", "freeboard")),
           "semisub": (("corners", "n_corners"), ("ring_radius", "ring_radius"), ("pontoon_width", "pontoon_width"),
                       ("pontoon_height", "pontoon_height"), ("column_radius", "corner_column_radius"),
                       ("mid_column_radius", "mid_column_radius"), ("draft", "draft"), ("freeboard", "freeboard"))}
_OPTIONS = {"length": "hull length [m]", "beam": "hull beam [m]", "radius": "cylinder radius [m]",
            "draft": "draft [m]", "freeboard": "freeboard [m]",
            "corners": "semisub: corner columns (3: the triangular layout of the thesis's platform)",
            "ring_radius": "semisub: ring centre to corner-column axes [m]",
            "pontoon_width": "semisub: pontoon width [m]",
            "pontoon_height": "semisub: pontoon height [m]", "column_radius": "semisub: corner-column radius [m]",
            "mid_column_radius": "semisub: mid-span column radius [m] (0: none)"}


def _member_row(text: str) -> tuple[float, ...]:
    """``x1,y1,z1,x2,y2,z2,D,Cd`` → 8 floats (argparse type; the values are checked by
    models.vessel.morison.Member)."""
    try:
        row = tuple(float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"not 8 comma-separated numbers x1,y1,z1,x2,y2,z2,D,Cd: {text!r}") from None
    if len(row) != 8:
        raise argparse.ArgumentTypeError(f"needs 8 comma-separated numbers x1,y1,z1,x2,y2,z2,D,Cd, "
                                         f"got {len(row)}: {text!r}")
    return row


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``vessel-fmu`` (for harness/cli.py's sub-parser)."""
    hull = parser.add_mutually_exclusive_group()
    hull.add_argument("--hull", choices=sorted(_SHAPES), default="wigley", help="parametric hull (default wigley)")
    hull.add_argument("--mesh", type=Path, help="closed hull mesh file (STL, GDF, NEMOH, … in m, body frame); "
                                                "needs --cog, --gyration and --aframe")
    for name, text in _OPTIONS.items():
        parser.add_argument(f"--{name.replace('_', '-')}", type=int if name == "corners" else float, help=text)
    parser.add_argument("--panel-size", type=float,
                        help="largest panel edge [m] (default: the panel rule, min(λ_min/5, a/10) from the last "
                             "frequency and the hull's smallest feature (a/6 for the Wigley), "
                             "models/vessel/panel_rule.py; semisub 2.5)")
    parser.add_argument("--mass", type=float, help="vessel mass [kg] (default: ρV, floating at the design waterline)")
    parser.add_argument("--cog", type=float, nargs=3, metavar=("X", "Y", "Z"), help="centre of gravity [m]")
    parser.add_argument("--gyration", type=float, nargs=3, metavar=("ROLL", "PITCH", "YAW"),
                        help="radii of gyration about G [m]")
    parser.add_argument("--aframe", type=float, nargs=3, metavar=("X", "Y", "Z"), help="A-frame sheave [m]")
    parser.add_argument("--omega", type=float, nargs=3, metavar=("FIRST", "LAST", "COUNT"),
                        default=DEFAULT_SHIP.omega, help="capytaine frequencies [rad/s] (default 0.1 2.5 25)")
    parser.add_argument("--directions", type=int, default=DEFAULT_SHIP.directions,
                        help="wave directions over 360° (default 12)")
    parser.add_argument("--member", type=_member_row, action="append", metavar="X1,Y1,Z1,X2,Y2,Z2,D,CD",
                        help="slender member with Morison drag: end points [m, body frame], diameter [m], "
                             "drag coefficient (repeatable; default none; write --member=-30,... when x1 is negative)")
    parser.add_argument("--tail-omega", type=float, default=DEFAULT_SHIP.tail_omega,
                        help="extend the diffraction force above the last frequency up to this [rad/s] "
                             "(default 5: JONSWAP down to Tp 3.8 s; models/vessel/hydrodb.py)")
    parser.add_argument("--output", type=Path, required=True, help="FMU file to write")


def hull_spec(args: argparse.Namespace) -> HullSpec:
    """The HullSpec the options describe (ValueError naming a missing/invalid option)."""
    common = dict(mass=args.mass, omega=(args.omega[0], args.omega[1], int(args.omega[2])),
                  directions=args.directions, members=args.member, tail_omega=args.tail_omega)
    if args.mesh is not None:
        missing = [f"--{n}" for n in ("cog", "gyration", "aframe") if getattr(args, n) is None]
        if missing:
            raise ValueError(f"--mesh needs {', '.join(missing)}")
        return HullSpec("mesh", {"path": str(args.mesh)}, tuple(args.cog), tuple(args.gyration), tuple(args.aframe),
                        **common)
    given = {key: getattr(args, option) for option, key in _SHAPES[args.hull] if getattr(args, option) is not None}
    mine = {option for option, _ in _SHAPES[args.hull]}
    unused = [f"--{n.replace('_', '-')}" for n in _OPTIONS if getattr(args, n) is not None and n not in mine]
    if unused:
        raise ValueError(f"{', '.join(unused)} do not apply to --hull {args.hull}")
    if args.hull == "wigley":
        shape = {**DEFAULT_SHIP.shape, **given, "panel_size": args.panel_size}
        length, beam, draft = shape["length"], shape["beam"], shape["draft"]
        defaults = ((0.0, 0.0, 0.6), (0.35 * beam, 0.25 * length, 0.25 * length), (-length / 2, 0.0, 6.0))
    elif args.hull == "semisub":
        shape = {**given, "panel_size": args.panel_size}
        full = {**keyword_defaults(semisub.semisub), **shape}
        ring = full["ring_radius"]
        defaults = ((0.0, 0.0, -4.0 / 9.0 * full["draft"]), (0.63 * ring, 0.63 * ring, 0.74 * ring),
                    (-ring, 0.0, full["freeboard"] + 2.0))
    else:
        required = [o for o, key in _SHAPES[args.hull] if o != "freeboard" and key not in given]
        if required:
            raise ValueError(f"--hull {args.hull} needs {', '.join('--' + n for n in required)}")
        shape = {**given, "panel_size": args.panel_size}
        draft, freeboard = shape["draft"], shape.get("freeboard", 2.0)
        half = (shape["radius"],) * 2 if args.hull == "cylinder" else (shape["length"] / 2, shape["beam"] / 2)
        height2 = (draft + freeboard) ** 2 / 12
        across = [h ** 2 / (4 if args.hull == "cylinder" else 3) for h in half]
        defaults = ((0.0, 0.0, -draft / 2),
                    (math.sqrt(across[1] + height2), math.sqrt(across[0] + height2), math.sqrt(sum(across))),
                    (-half[0], 0.0, freeboard + 2.0))
    cog, gyration, aframe = (tuple(v) if v is not None else d
                             for v, d in zip((args.cog, args.gyration, args.aframe), defaults))
    return HullSpec(args.hull, shape, cog, gyration, aframe, **common)


def built_by_vessel_fmu(path: Path) -> bool:
    """Whether ``path`` is a Vessel FMU tethersim built (a zip whose modelDescription.xml
    names model Vessel by author tethersim): what ``vessel-fmu`` may replace."""
    try:
        with zipfile.ZipFile(path) as fmu:
            root = ElementTree.fromstring(fmu.read("modelDescription.xml"))
    except (OSError, KeyError, zipfile.BadZipFile, ElementTree.ParseError):
        return False
    return root.get("author") == "tethersim" and root.get("modelName") == "Vessel"


def run(args: argparse.Namespace) -> int:
    """Build the FMU the options describe; print its path.  The output is checked first
    (it can be written, and replaces nothing but a Vessel FMU tethersim built:
    :func:`built_by_vessel_fmu`), before the panel-method solution."""
    spec = hull_spec(args)
    check_output_file(args.output, built_by_vessel_fmu, "Vessel FMU")
    if spec.kind != "mesh":
        how = "" if args.panel_size is not None else " (panel rule)" if spec.kind in KINDS else " (default)"
        print(f"panel size {spec.panel_size():.4g} m{how}")
    args.output.parent.mkdir(parents=True, exist_ok=True)
    path = build("Vessel", args.output.parent, resources=lambda stage, cache: vessel_resources(stage, cache, spec),
                 filename=args.output.name)
    print(f"built {path}")
    return 0
