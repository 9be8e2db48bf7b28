//! Checks of a component's bytes before anything compiles them: a component whose code
//! Cranelift would spend minutes and gigabytes on (one enormous function body), or
//! that declares more memory than an execution may use, is refused in microseconds.

use crate::error::LoadError;
use crate::sandbox::Limits;
use wasmparser::{Parser, Payload};

/// Bytes in one WebAssembly page.
const PAGE: u64 = 64 << 10;

/// Walks every core module inside the component (without validating or compiling)
/// and refuses what exceeds `limits`.
pub(crate) fn precheck(bytes: &[u8], limits: &Limits) -> Result<(), LoadError> {
    let mut module = 0usize;
    let mut declared_memory = 0u64;
    for payload in Parser::new(0).parse_all(bytes) {
        // A malformed binary is left to the compiler, whose message is better.
        let Ok(payload) = payload else {
            return Ok(());
        };
        match payload {
            Payload::ModuleSection { .. } => module += 1,
            Payload::CodeSectionEntry(body) => {
                let size = body.range().len();
                if size > limits.function_body {
                    return Err(LoadError::Limit(format!(
                        "core module {module} has a function body of {size} bytes \
                         (limit {} bytes)",
                        limits.function_body
                    )));
                }
            }
            Payload::MemorySection(memories) => {
                for m in memories.into_iter().flatten() {
                    let page = m.page_size_log2.map_or(PAGE, |l| 1u64 << l);
                    declared_memory =
                        declared_memory.saturating_add(m.initial.saturating_mul(page));
                }
            }
            _ => {}
        }
    }
    if declared_memory > limits.memory as u64 {
        return Err(LoadError::Limit(format!(
            "the component's memories start at {declared_memory} bytes in all, more than \
             an execution may use ({} bytes)",
            limits.memory
        )));
    }
    Ok(())
}
