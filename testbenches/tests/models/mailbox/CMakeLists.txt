lnt_add_gtest(mailbox LABEL models SOURCES test_mailbox.cpp LIBS lnt_models SYSTEMC)
