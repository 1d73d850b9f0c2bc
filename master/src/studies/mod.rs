//! Studies on the trucks, computation only (their reports are the command line's): the
//! sensitivity of Table 1 to the numbers the paper does not give.

pub mod sensitivity;
