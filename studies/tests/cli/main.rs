//! The `stepwise` command line, run as a user runs it (the built binary, its exit codes, its files and
//! JSON), in one binary: the commands (`commands`), every command the docs' code blocks show (`docs`),
//! `stepwise scene` (`scene`), `stepwise stiffness` (`stiffness`), typed equations with parameters,
//! second-order input and energy (`typed`).

mod commands;
mod docs;
mod scene;
mod stiffness;
mod typed;
