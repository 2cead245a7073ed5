"""C code generation from the fjmodel CasADi Functions (see the C-export issue)."""
