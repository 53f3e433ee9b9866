"""``flightlife mesh``: build the flight mesh of a case and write it (.msh, .vtu, .xdmf)."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..input.adapters import geometry_from_case, mesh_options_from_case
from ..input.paths import check_output_file
from .common import add_case_arguments, case_from_args, print_json

HELP = "build the helicoid flight mesh of a case (new flight) and write it with meshio"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_case_arguments(parser)
    parser.add_argument("--kind", choices=("hex", "tet"), default=None, help="element kind (default: mesh.kind)")
    ext = parser.add_mutually_exclusive_group()
    ext.add_argument("--sector-deg", type=float, default=None, metavar="X", help="mesh a helical sector of X degrees")
    ext.add_argument("--turns", type=float, default=None, metavar="N", help="mesh N full turns")
    parser.add_argument("--out", required=True, metavar="FILE", help="output mesh: .msh, .vtu or .xdmf")
    parser.add_argument("--json", action="store_true", help="print a JSON summary instead of text")


def run(args: argparse.Namespace) -> int:
    from mesh import build_flight, write_mesh
    from mesh.export import check_path
    from mesh.measure import face_area_m2, mesh_volume_m3

    check_path(args.out)
    check_output_file(args.out, "--out")  # before any work: nothing is left half-done
    case = case_from_args(args)
    geom, profile, hf = geometry_from_case(case)
    opts = mesh_options_from_case(case)
    if args.kind:
        opts["kind"] = args.kind
    if args.sector_deg is not None:
        opts.pop("turns", None)
        opts["extent_deg"] = args.sector_deg
    elif args.turns is not None:
        opts.pop("extent_deg", None)
        opts["turns"] = args.turns
    fm = build_flight(geom, profile, hardfacing_thickness_m=hf, **opts)
    out = write_mesh(Path(args.out), fm)
    summary = {
        "elements": int(fm.mesh.t.shape[1]),
        "nodes": int(fm.mesh.p.shape[1]),
        "volume_m3": mesh_volume_m3(fm),
        "carrying_area_m2": face_area_m2(fm, "carrying"),
        "shaft_area_m2": face_area_m2(fm, "shaft"),
        "min_scaled_jacobian": fm.quality.min_scaled_jacobian,
        "max_aspect_ratio": fm.quality.max_aspect_ratio,
        "kind": fm.kind,
        "thickness_basis": fm.geometry.thickness_basis,
        "extent_deg": fm.extent_rad * 180.0 / 3.141592653589793,
        "effective_outer_radius_m": fm.effective_outer_radius_m,
        "subdomains": sorted(fm.mesh.subdomains),
        "out": str(out),
    }
    if args.json:
        print_json(summary)
    else:
        basis = "normal to the face" if summary["thickness_basis"] == "normal" else "axial"
        print(
            f"{summary['kind']} mesh, {summary['extent_deg']:g} deg: {summary['elements']} elements, "
            f"{summary['nodes']} nodes (thickness {basis})"
        )
        print(f"volume {summary['volume_m3']:.6e} m^3, carrying face {summary['carrying_area_m2']:.6e} m^2")
        print(
            f"min scaled Jacobian {summary['min_scaled_jacobian']:.4f}, "
            f"max aspect ratio {summary['max_aspect_ratio']:.3g}"
        )
        print(f"wrote {out}")
    return 0
