//! The C library's integration tests, one binary: the generated header is up to date, and the C
//! and C++ programs compile with -Wall -Wextra -Werror and run (under valgrind in CI).

mod c_programs;
mod header;
