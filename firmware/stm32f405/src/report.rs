//! Where the firmware's lines go: USART1 by default, as a board prints; with the `defmt`
//! feature, defmt over RTT to the debug probe (`cargo hw`). The lines read the same either
//! way: [`say!`] takes one format string for both.

#[cfg(not(feature = "defmt"))]
use crate::usart::Usart1;
use stm32f4::stm32f405::{GPIOA, RCC, USART1};

/// The output: USART1, or nothing to hold for RTT.
pub struct Out {
    /// USART1, which [`say!`] writes to.
    #[cfg(not(feature = "defmt"))]
    pub usart: Usart1,
}

impl Out {
    /// Sets up the output for an APB2 clock of `apb2` Hz (USART1's baud divider).
    pub fn new(usart: USART1, gpioa: &GPIOA, rcc: &RCC, apb2: u32) -> Self {
        #[cfg(feature = "defmt")]
        {
            let _ = (usart, gpioa, rcc, apb2);
            Out {}
        }
        #[cfg(not(feature = "defmt"))]
        Out {
            usart: Usart1::new(usart, gpioa, rcc, apb2),
        }
    }
}

/// One line out: `say!(out, "format {}", args)`, the format string in the syntax core::fmt
/// and defmt share (`{}`, `{:016x}`).
#[macro_export]
macro_rules! say {
    ($out:expr, $($arg:tt)*) => {{
        #[cfg(feature = "defmt")]
        {
            let _ = &$out;
            defmt::println!($($arg)*);
        }
        #[cfg(not(feature = "defmt"))]
        {
            let _ = core::fmt::Write::write_fmt(
                &mut $out.usart,
                format_args!("{}\n", format_args!($($arg)*)),
            );
        }
    }};
}
