checkout_add_test(config_test SOURCES config_test.cc LIBS checkout_app)
