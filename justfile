# Thin wrappers over cargo; `just ci` is exactly what CI runs.

default:
    @just --list

fmt:
    cargo fmt --all

lint:
    cargo clippy --workspace --all-targets -- -D warnings

test:
    cargo nextest run --workspace && cargo test --doc --workspace

doc:
    RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps

bench:
    cargo bench --workspace

reproduce *ARGS:
    cargo run --release -p stepwise-studies -- reproduce {{ARGS}}

ci:
    bash .ci/run
