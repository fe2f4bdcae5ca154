# The schema SQL is compiled in; editing a schema/ file regenerates the source.
file(GLOB schema_files ${CMAKE_SOURCE_DIR}/schema/*.sql)
set(embedded ${CMAKE_CURRENT_BINARY_DIR}/schema_migrations.cc)
add_custom_command(OUTPUT ${embedded}
  COMMAND ${CMAKE_COMMAND} -DSCHEMA_DIR=${CMAKE_SOURCE_DIR}/schema -DOUT=${embedded}
          -DHEADER=ledger/migrations.h -DNAMESPACE=checkout::ledger -DTYPE=Migration
          -DFUNCTION=builtin_migrations -P ${CMAKE_SOURCE_DIR}/cmake/embed_sql.cmake
  DEPENDS ${schema_files} ${CMAKE_SOURCE_DIR}/cmake/embed_sql.cmake
  COMMENT "Embedding ledger schema migrations")

add_library(checkout_ledger STATIC sqlite.cc migrations.cc ledger.cc ledger_queries.cc ${embedded})
target_include_directories(checkout_ledger PUBLIC ${CMAKE_SOURCE_DIR}/server)
target_link_libraries(checkout_ledger PUBLIC SQLite::SQLite3 nlohmann_json::nlohmann_json)
