# Real PostgreSQL (Debian's postgresql package) in a temp folder per test; tests
# skip with a message when its binaries are missing.
checkout_add_test(replication_settings_test SOURCES settings_test.cc LIBS checkout_replication)
checkout_add_test(replication_central_test SOURCES central_test.cc LIBS checkout_replication)
checkout_add_test(replication_shipper_test SOURCES shipper_test.cc LIBS checkout_replication)
checkout_add_test(replication_chain_queries_test SOURCES chain_queries_test.cc LIBS checkout_replication)
checkout_add_test(replication_pg_test SOURCES pg_test.cc LIBS checkout_replication)
checkout_add_test(replication_ledger_source_test SOURCES ledger_source_test.cc LIBS checkout_replication)
