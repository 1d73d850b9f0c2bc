//! The FMI functions of a loaded shared library, resolved once.

use fmi_export::abi;

macro_rules! functions_struct {
    ($($export:ident: $alias:ident / $sys:ident = $imp:ident($($arg:ident: $ty:ty),*) -> $ret:ty;)*) => {
        /// Every FMI 2.0 common and co-simulation function of one library. All 34 are resolved
        /// so an incomplete binary is refused at load; the master calls the ones it needs.
        #[allow(dead_code)]
        pub struct Functions {
            $(
                #[doc = concat!("The library's `", stringify!($export), "`.")]
                pub $imp: abi::$alias,
            )*
        }

        impl Functions {
            /// Resolves all 34 functions; an error names the first one missing.
            ///
            /// # Safety
            /// `lib` must be an FMI 2.0 binary whose symbols have the standard's signatures.
            pub unsafe fn resolve(lib: &libloading::Library) -> Result<Self, String> {
                Ok(Functions {
                    $($imp: unsafe {
                        *lib.get::<abi::$alias>(concat!(stringify!($export), "\0").as_bytes())
                            .map_err(|_| format!("the binary does not export {}", stringify!($export)))?
                    },)*
                })
            }
        }
    };
}
fmi_export::for_each_fmi2_function!(functions_struct);
