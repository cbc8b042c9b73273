//! wbc-sim: closed-loop validation of wbc controllers in MuJoCo.
