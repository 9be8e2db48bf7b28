//! A `wasi:cli/command` component: a real component, but not of the skill world.

fn main() {
    println!("hello from a component that is not a skill");
}
