//! The macros that turn a version's function list (`fmi2_functions!`, `fmi3_functions!`) into
//! its `Call` enum with the table of allowed states, and into the exported functions: one set of
//! macros for both versions, parametrized by the version's module, handle type and status code.

/// Defines `Call` from a version's list: one variant per function, its allowed states and its C
/// name.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi_define_calls {
    ({ $version:ident, $section:literal } $( $name:ident ( $($arg:ident : $ty:ty),* $(,)? ) $(-> $void:ident)? in $allowed:ident
           => |$inst:ident| $body:expr ; )*) => {
        /// A function of this FMI version that takes an instance.
        #[allow(non_camel_case_types)]
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub enum Call { $($name),* }

        impl Call {
            pub const ALL: &'static [Call] = &[$(Call::$name),*];

            /// The standard's table of the states the call is allowed in.
            pub const fn allowed(self) -> $crate::state_machine::Allowed {
                match self { $(Call::$name => $crate::$version::sets::$allowed),* }
            }

            /// The C name, for log messages.
            pub const fn name(self) -> &'static str {
                match self { $(Call::$name => stringify!($name)),* }
            }
        }

        impl $crate::guard::CallInfo for Call {
            fn name(self) -> &'static str {
                Call::name(self)
            }
            fn allowed(self) -> $crate::state_machine::Allowed {
                Call::allowed(self)
            }
            const STATE_MACHINE: &'static str = $section;
        }
    };
}

/// Generates every exported function of a version's list for model `$M`.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi_export_functions {
    ({ $M:ty, $version:ident, $handle:ty, $code:ident }
     $( $name:ident ( $($arg:ident : $ty:ty),* $(,)? ) $(-> $void:ident)? in $allowed:ident
           => |$inst:ident| $body:expr ; )*) => {
        $( $crate::__fmi_export_one! { $M, $version, $handle, $code; $name ( $($arg : $ty),* ) $(-> $void)? => |$inst| $body } )*
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __fmi_export_one {
    ($M:ty, $version:ident, $handle:ty, $code:ident; $name:ident ( $($arg:ident : $ty:ty),* ) -> void => |$inst:ident| $body:expr) => {
        /// # Safety
        /// Arguments as the FMI standard defines them.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(c: $handle, $($arg: $ty),*) {
            let _ = unsafe {
                $crate::guard::guard::<$M, _>(
                    c,
                    $crate::$version::calls::Call::$name,
                    &|| $crate::__fmi_arguments!($name $(, $arg)*),
                    |$inst| $body,
                )
            };
        }
        $crate::paste::paste! { const _: [<$name TYPE>] = Some($name); }
    };
    ($M:ty, $version:ident, $handle:ty, $code:ident; $name:ident ( $($arg:ident : $ty:ty),* ) => |$inst:ident| $body:expr) => {
        /// # Safety
        /// Arguments as the FMI standard defines them.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(c: $handle, $($arg: $ty),*) -> u32 {
            unsafe {
                $crate::guard::guard::<$M, _>(
                    c,
                    $crate::$version::calls::Call::$name,
                    &|| $crate::__fmi_arguments!($name $(, $arg)*),
                    |$inst| $body,
                )
            }
            .$code()
        }
        $crate::paste::paste! { const _: [<$name TYPE>] = Some($name); }
    };
}

/// "fmi2DoStep(currentCommunicationPoint = 0.0, communicationStepSize = 0.1, ...)" for logCalls.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi_arguments {
    ($name:ident $(, $arg:ident)*) => {{
        let parts: &[String] = &[$(format!("{} = {:?}", stringify!($arg), $arg)),*];
        format!("{}({})", stringify!($name), parts.join(", "))
    }};
}
