# Writes OUT, a C++ source defining builtin_migrations() from the SQL files in
# SCHEMA_DIR (named NNNN_name.sql), in version order.
file(GLOB files RELATIVE ${SCHEMA_DIR} ${SCHEMA_DIR}/[0-9][0-9][0-9][0-9]_*.sql)
list(SORT files)
set(body "")
foreach(f ${files})
  string(SUBSTRING ${f} 0 4 num)
  math(EXPR version "${num}")
  file(READ ${SCHEMA_DIR}/${f} sql)
  string(APPEND body "    {${version}, \"${f}\", R\"checkout_sql(${sql})checkout_sql\"},\n")
endforeach()
file(WRITE ${OUT}.tmp "// Generated from schema/ by embed_schema.cmake. Do not edit.\n#include \"ledger/migrations.h\"\n\nnamespace checkout::ledger {\nconst std::vector<Migration>& builtin_migrations() {\n  static const std::vector<Migration> all = {\n${body}  };\n  return all;\n}\n}  // namespace checkout::ledger\n")
execute_process(COMMAND ${CMAKE_COMMAND} -E copy_if_different ${OUT}.tmp ${OUT})
