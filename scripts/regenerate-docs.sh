#!/usr/bin/env bash
# Regenerate every committed figure and table that shows a default result, after a change that
# moves one (the brief: "regenerate every committed figure and table and state the before and
# after"). Run from the repository root after `pip install -e .`; about 10 minutes on 2 cores
# (the full model-ladder study is most of it). Writes:
#   docs/img/lx200_{thickness,margins,margins_jam,flight_3d}.png  the main job (flightlife life cases/lx200.toml)
#   out/regen/README-main-job.txt                        the README's first paragraph: the main job's time
#                                                        as a multiple of the import floor and its solves
#   docs/img/design_check_{life_map,pareto}.png          cases/sweep_design_check.toml
#   docs/img/design_check.png, out/regen/design_check.txt  its design check: chart and answer (README)
#   docs/study/{study.csv,study.json,study.png}          the model-ladder study
#   out/regen/README-default-life.txt                    the README's "default case's life" block: what the
#                                                        main job prints
# and prints the text blocks the README quotes, to paste where it shows them.
# --skip-study leaves docs/study as it is (the study takes most of the time).
set -euo pipefail
cd "$(dirname "$0")/.."
work=out/regen
rm -rf "$work"
mkdir -p "$work" docs/img docs/study
fl() { python -m cases.cli "$@"; }

echo "== the main job, as a newcomer runs it (every output, into out/lx200/ of its own folder)" >&2
root=$PWD
mkdir -p "$work/newcomer"
{ echo '$ flightlife life cases/lx200.toml'; (cd "$work/newcomer" && python -m cases.cli life "$root/cases/lx200.toml" -q); } \
    > "$work/README-default-life.txt"
cp "$work/newcomer/out/lx200/thickness.png" docs/img/lx200_thickness.png
cp "$work/newcomer/out/lx200/margins.png" docs/img/lx200_margins.png
cp "$work/newcomer/out/lx200/margins_jam.png" docs/img/lx200_margins_jam.png
cp "$work/newcomer/out/lx200/flight_3d.png" docs/img/lx200_flight_3d.png
echo "== the main job's time against the import floor and its solves (the README's first paragraph)" >&2
python bench/bench_main_job.py --rounds 5 --readme > "$work/main-job.jsonl"
tail -n 1 "$work/main-job.jsonl" > "$work/README-main-job.txt"

echo "== inspection restart" >&2
fl life cases/lx200.toml --inspection cases/lx200_inspection.csv --no-output > "$work/inspection.txt"

echo "== design-check sweep" >&2
fl sweep cases/sweep_design_check.toml --out "$work/dc" --map flight.pitch_m,operation.speed_rpm -q
cp "$work/dc/life_map.png" docs/img/design_check_life_map.png
cp "$work/dc/pareto_throughput_life.png" docs/img/design_check_pareto.png
cp "$work/dc/design_check.png" docs/img/design_check.png
# the design check's answer, as the README quotes it (a resume runs nothing and prints it)
fl sweep cases/sweep_design_check.toml --out "$work/dc" --resume --no-plots 2>/dev/null > "$work/design_check.txt"

echo "== calibration table" >&2
fl calibrate cases/lx200.toml cases/edem_table7.csv --on 3 > "$work/calibration.txt"

if [ "${1:-}" != "--skip-study" ]; then
    echo "== model-ladder study" >&2
    fl study cases/lx200.toml --out "$work/study" > "$work/study.txt"
    cp "$work/study/study.csv" "$work/study/study.json" "$work/study/study.png" docs/study/
fi

for f in README-main-job README-default-life inspection calibration design_check; do
    echo "---- $work/$f.txt"
    cat "$work/$f.txt"
done
