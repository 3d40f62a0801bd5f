"""``mbmc vectors``: new valid stress streams with expected outputs, in the package layout."""

from __future__ import annotations

from pathlib import Path


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "vectors", help="generate new stress streams with their expected outputs",
        description="Write COUNT valid streams of the syntax-level stress generator, each in its own folder "
                    "with stream.mbmc, expected.exr, expected.md5, trace.txt and case.json (the layout of "
                    "bitstreams/), so `mbmc conform --suite DIR` runs them. Same seed, same bytes.")
    p.add_argument("--profile", type=int, choices=(0, 1, 2), default=2)
    p.add_argument("--level", type=int, choices=(1, 2, 3), default=1)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--count", type=int, default=10)
    p.add_argument("-o", "--output", required=True, metavar="DIR")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..conformance.cases import Case
    from ..conformance.package import build_case, write_case, write_index
    from ..conformance.stress import random_recipe
    from ..errors import ParameterError
    if args.count < 1:
        raise ParameterError(f"--count must be >= 1, got {args.count}")
    out = Path(args.output)
    metas = []
    for k in range(args.count):
        seed = args.seed + k
        recipe = {"generator": "stress", **random_recipe(args.profile, args.level, seed)}
        case = Case(f"vec_p{args.profile}_l{args.level}_s{seed}", "stress",
                    (f"random stress stream, profile {args.profile}, level {args.level}, seed {seed}",), recipe)
        metas.append(write_case(out, case, build_case(case)))
    write_index(out)   # README.md, lists/, SHA256SUMS
    print(f"wrote {len(metas)} cases to {out}")
    return 0
