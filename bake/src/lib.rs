//! The baker: a tetrahedral mesh file and a tissue material in, `static` tables for
//! springmesh out. The layers in the order a bake runs them:
//!
//! - [`import`]: gmsh 4.1 and TetGen files read and checked, every problem an error that
//!   names the line; the reverse Cuthill-McKee order that narrows the springs' bandwidth.
//! - [`homogenize`]: the volume terms set from the mesh's relaxed response, with
//!   [`stiffness`], the f64 stiffness matrix it solves with.
//! - [`bake`]: the build at run time, as firmware would without baking, and the source file
//!   of its tables.

pub mod bake;
pub mod homogenize;
pub mod import;
pub mod stiffness;

/// Parses the command line, or prints clap's message (help, version, or the error naming the
/// argument) and exits: 0 for help and version, 1 for an error.
pub fn parse_args<T: clap::Parser>() -> T {
    T::try_parse().unwrap_or_else(|e| {
        let code = if e.use_stderr() { 1 } else { 0 };
        let _ = e.print();
        std::process::exit(code)
    })
}
