//! The `stepwise` command line, run as a user runs it (the built binary, its exit codes, its files and
//! JSON), in one binary: the commands and every command the docs show (`commands`), `stepwise scene`
//! (`scene`), `stepwise stiffness` (`stiffness`).

mod commands;
mod scene;
mod stiffness;
