#!/bin/sh
# One-off diagnostic (#13): env steps/s of two worktrees' code, measured side by side (one
# env_ab.py process per core, started together, N times), so that both see the same machine:
# on the machine of session 15 the speed of one core drifted by 20-40 % within minutes, and
# pairs of runs one after the other gave ratios from 0.80 to 1.52 for the same two commits.
# Usage: sh env_ab_side_by_side.sh WORKTREE_A WORKTREE_B [N]   (prints "A B" per round)
here=$(dirname "$0")
python=${PYTHON:-python}
for _ in $(seq "${3:-5}"); do
    "$python" "$here/env_ab.py" "$1" > /tmp/env_ab_a.$$ 2>/dev/null &
    "$python" "$here/env_ab.py" "$2" > /tmp/env_ab_b.$$ 2>/dev/null
    wait
    echo "$(tail -1 /tmp/env_ab_a.$$) $(tail -1 /tmp/env_ab_b.$$)"
done
rm -f /tmp/env_ab_a.$$ /tmp/env_ab_b.$$
