#!/usr/bin/env bash
# The layering rule of STYLE.md ("Settings beside their code"): the lower layers (solver/core,
# solver/step, solver/anim, solver/io) and the renderer never include a header of solver/sim, so
# that a settings type cannot drift back into the scene. Run by ctest (test `layering`); prints each
# offending FILE:LINE and fails. Usage: check_layering.sh SOURCE_DIR
set -u
root="${1:?usage: check_layering.sh SOURCE_DIR}"
cd "$root" || exit 2
lower=(solver/core solver/step solver/anim solver/io render)
for dir in "${lower[@]}"; do
    [ -d "$dir" ] || { echo "check_layering: no folder $root/$dir" >&2; exit 2; }
done
# grep exits 1 when nothing matches: the rule holds.
pattern='^[[:space:]]*#[[:space:]]*include[[:space:]]*[<"]solver/sim/'
hits=$(grep -rnE --include='*.h' --include='*.cpp' "$pattern" "${lower[@]}")
status=$?
[ "$status" -le 1 ] || exit 2
if [ -n "$hits" ]; then
    echo "check_layering: a lower layer includes solver/sim (move the type it needs beside its code):" >&2
    sed 's/^/  /' <<< "$hits" >&2
    exit 1
fi
echo "check_layering: ${lower[*]} include nothing of solver/sim"
