#!/usr/bin/env bash
# patch_crates.sh: unpack the published crates this repo patches and apply our patches to them.
#
#   launch_scripts/patch_crates.sh        (build_env.sh runs it before every build)
#
# For every patches/<crate>-<version>.patch: the crate's published .crate archive (from cargo's
# own download cache, fetched with `cargo fetch` through a throw-away manifest when missing) is
# checked against the SHA-256 below, unpacked into target/patched/<crate>-<version>, and the
# patch applied with `git apply`. Cargo.toml's [patch.crates-io] points at that directory. Only
# our patch is in the repository, never the crate's code. Idempotent: a stamp holding the
# patch's own SHA-256 skips the work when nothing changed.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="$root/target/patched"
cargo_home="${CARGO_HOME:-$HOME/.cargo}"

# crate version sha256-of-the-published-.crate
crates=(
    "rustdds 0.15.1 42683a88b9dc025d7d45771b88d20846443b4901ec4b045ca78b8dd316ab616f"
)

die() { echo "patch_crates.sh: $*" >&2; exit 1; }

archive_of() {
    local name=$1 version=$2 found
    found=$(find "$cargo_home"/registry/cache -mindepth 2 -maxdepth 2 -name "$name-$version.crate" 2>/dev/null | head -n 1 || true)
    if [ -z "$found" ]; then
        local fetch="$out/.fetch-$name-$version"
        rm -rf "$fetch" && mkdir -p "$fetch/src"
        printf '[package]\nname = "fetch-%s"\nversion = "0.0.0"\nedition = "2021"\n[dependencies]\n%s = "=%s"\n' \
            "$name" "$name" "$version" >"$fetch/Cargo.toml"
        : >"$fetch/src/lib.rs"
        (cd "$fetch" && cargo fetch -q) >&2 || die "cargo fetch of $name $version failed"
        rm -rf "$fetch"
        found=$(find "$cargo_home"/registry/cache -mindepth 2 -maxdepth 2 -name "$name-$version.crate" 2>/dev/null | head -n 1 || true)
        [ -n "$found" ] || die "$name-$version.crate is not in $cargo_home/registry/cache after cargo fetch"
    fi
    echo "$found"
}

for entry in "${crates[@]}"; do
    read -r name version sha <<<"$entry"
    patch="$root/patches/$name-$version.patch"
    [ -f "$patch" ] || die "$patch is missing"
    dir="$out/$name-$version"
    stamp="$(sha256sum "$patch" | cut -d' ' -f1)"
    if [ -f "$dir/.metro_ride_patch" ] && [ "$(cat "$dir/.metro_ride_patch")" = "$stamp" ]; then
        continue
    fi
    archive=$(archive_of "$name" "$version")
    got=$(sha256sum "$archive" | cut -d' ' -f1)
    [ "$got" = "$sha" ] || die "$archive: SHA-256 $got, expected $sha; refusing to patch it"
    rm -rf "$dir" && mkdir -p "$out"
    tar -xzf "$archive" -C "$out"
    [ -d "$dir" ] || die "$archive did not unpack into $dir"
    # The ceiling keeps git from finding this repository around target/: inside a repository,
    # `git apply` resolves the patch's paths against its top level and silently skips them.
    (cd "$dir" && GIT_CEILING_DIRECTORIES="$out" git apply -p1 --whitespace=nowarn "$patch") \
        || die "$patch does not apply to $name $version"
    grep -q "metro_ride patch" "$dir/$(sed -n 's|^+++ b/||p' "$patch" | head -n 1)" \
        || die "$patch left $name $version unchanged"
    echo "$stamp" >"$dir/.metro_ride_patch"
    echo "patch_crates.sh: $name $version patched ($(basename "$patch"))" >&2
done
