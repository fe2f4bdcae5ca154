# Ledger shipping into the chain's central PostgreSQL (libpq), and checkout-chain,
# the head-office tool over it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBPQ REQUIRED IMPORTED_TARGET libpq)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)

# The central schema is compiled in, like the store's.
file(GLOB central_files ${CMAKE_SOURCE_DIR}/schema/central/*.sql)
set(central_embedded ${CMAKE_CURRENT_BINARY_DIR}/central_migrations.cc)
add_custom_command(OUTPUT ${central_embedded}
  COMMAND ${CMAKE_COMMAND} -DSCHEMA_DIR=${CMAKE_SOURCE_DIR}/schema/central -DOUT=${central_embedded}
          -DHEADER=replication/central.h -DNAMESPACE=checkout::replication -DTYPE=CentralMigration
          -DFUNCTION=central_migrations -P ${CMAKE_SOURCE_DIR}/cmake/embed_sql.cmake
  DEPENDS ${central_files} ${CMAKE_SOURCE_DIR}/cmake/embed_sql.cmake
  COMMENT "Embedding central schema migrations")

add_library(checkout_replication STATIC pg.cc settings.cc ledger_source.cc central.cc shipper.cc
  chain_queries.cc ${central_embedded})
target_include_directories(checkout_replication PUBLIC ${CMAKE_SOURCE_DIR}/server)
target_link_libraries(checkout_replication PUBLIC checkout_ledger PkgConfig::LIBPQ Threads::Threads
  PRIVATE OpenSSL::Crypto)

add_executable(checkout-chain chain_main.cc)
target_link_libraries(checkout-chain PRIVATE checkout_replication)
install(TARGETS checkout-chain RUNTIME DESTINATION bin)
