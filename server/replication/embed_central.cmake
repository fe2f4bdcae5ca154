# Writes OUT, a C++ source defining central_migrations() from the SQL files in
# SCHEMA_DIR (named NNNN_name.sql), in version order.
file(GLOB files RELATIVE ${SCHEMA_DIR} ${SCHEMA_DIR}/[0-9][0-9][0-9][0-9]_*.sql)
list(SORT files)
set(body "")
foreach(f ${files})
  string(SUBSTRING ${f} 0 4 num)
  math(EXPR version "${num}")
  file(READ ${SCHEMA_DIR}/${f} sql)
  string(APPEND body "    {${version}, \"${f}\", R\"central_sql(${sql})central_sql\"},\n")
endforeach()
file(WRITE ${OUT}.tmp "// Generated from schema/central/ by embed_central.cmake. Do not edit.\n#include \"replication/central.h\"\n\nnamespace checkout::replication {\nconst std::vector<CentralMigration>& central_migrations() {\n  static const std::vector<CentralMigration> all = {\n${body}  };\n  return all;\n}\n}  // namespace checkout::replication\n")
execute_process(COMMAND ${CMAKE_COMMAND} -E copy_if_different ${OUT}.tmp ${OUT})
