#!/usr/bin/env bash
# Seeds the fuzz corpora (fuzz/corpus/TARGET, not committed) from the repository's own inputs:
# the model and node configurations, the test bags and their metadata.yaml, the profiles.
# Then: cargo +nightly fuzz run TARGET -- -max_total_time=600   (see fuzz/README.md)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
c="$root/fuzz/corpus"
mkdir -p "$c/config_loader" "$c/bag_reader" "$c/params_and_args" "$c/profiles_and_cdr"
cp "$root/config/mr73.yaml" "$c/config_loader/"
for bag in "$root"/tests/data/*/; do
    name="$(basename "$bag")"
    cp "$bag"/*.mcap "$c/bag_reader/" 2>/dev/null || true
    [ -f "$bag/metadata.yaml" ] && cp "$bag/metadata.yaml" "$c/bag_reader/$name.metadata.yaml"
done
cp "$root/config/node.yaml" "$c/params_and_args/"
printf -- '-p\nevaluation_rate_hz:=2.0\n-r\n__node:=car7\n-r\n/train/speed:=/car7/speed\n' \
    > "$c/params_and_args/args.txt"
cp "$root/config/demo_profile.csv" "$c/profiles_and_cdr/"
head -c 4000 "$root/tests/data/synthetic_profile.csv" > "$c/profiles_and_cdr/track_head.csv"
# CDR Float64 16.7 and a Clock: encapsulation header (CDR little endian) + payload.
printf '\x00\x01\x00\x00\x33\x33\x33\x33\x33\xb3\x30\x40' > "$c/profiles_and_cdr/float64.cdr"
printf '\x00\x01\x00\x00\x80\x3d\x54\x65\x00\xca\x9a\x3b' > "$c/profiles_and_cdr/clock.cdr"
echo "seeded $c"
