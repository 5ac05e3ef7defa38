# Writes the YAML file IN into a C++ header OUT as a raw string literal.
file(READ ${IN} content)
file(WRITE ${OUT} "#pragma once\n// Generated from ${IN}; do not edit.\nstatic const char kPaperExampleYaml[] = R\"ftcyaml(${content})ftcyaml\";\n")
