//! The plugin API's integration tests, one binary: built-in strategies, the generated header,
//! loading plugin libraries.

mod builtins;
mod header;
mod loading;
mod support;
