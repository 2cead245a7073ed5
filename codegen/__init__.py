"""The C export (installed as ``fjmodel.codegen``): the registry of exported Functions
(``registry``, configured by ``ExportConfig``), generation into ``generated_c/``
(``generate``), building with plain make (``build``), the checks of the C against Python
(``check``), the footprint report (``footprint``) and the compiled square runner
(``native``). It sits beside the study, on top of the library, and never imports it."""
