//! The building blocks the hand-written SARL and DS-RNN passes share: a Linear layer inside the
//! flat parameter vector (`linear`), SB3's tanh policy and value heads (`tanh_head`), and the
//! fusion layers and heads after the extractor (`fusion_heads`).

pub mod fusion_heads;
pub mod linear;
pub mod tanh_head;
