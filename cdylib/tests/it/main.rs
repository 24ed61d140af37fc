//! The C library's integration tests, one binary: the generated header is up to date, the C
//! and C++ programs and the FMI 3.0 host compile with -Wall -Wextra -Werror and run (under
//! valgrind in CI), and the C API and FMI exports survive bounded fuzzing under ASan and UBSan.

mod c_programs;
mod fmi3_host;
mod fuzz;
mod header;
