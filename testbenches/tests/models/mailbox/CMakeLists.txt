lnt_add_gtest(mailbox LABEL models SOURCES test_mailbox.cpp LIBS lnt_models SYSTEMC)
# sc_main sits in a static library that nothing before libsystemc references: pull it in.
