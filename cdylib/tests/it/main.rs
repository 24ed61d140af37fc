//! The C library's integration tests, one binary: the generated header is up to date, the C
//! and C++ programs compile with -Wall -Wextra -Werror and run (under valgrind in CI), and the C
//! API and FMI exports survive bounded fuzzing under ASan and UBSan.

mod c_programs;
mod fuzz;
mod header;
