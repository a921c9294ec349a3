//! FMI 3.0 misuse suite (to be written).
