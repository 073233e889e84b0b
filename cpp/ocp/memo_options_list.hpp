// Ipopt's OptionsList with its lookups remembered.
//
// Every OptimizeNLP initialises Ipopt's algorithm objects afresh, and they read
// some hundreds of options from the list: each lookup searches the registry,
// lower-cases a copy of the name, searches the list and parses the stored
// string. Values change only when the list does, so each answer is kept until
// any setter, Unset, clear or assignment forgets them all. Lost: Ipopt's
// count of how often an option was read (print_user_options' "used" column).
#pragma once

#include <string>
#include <unordered_map>
#include <vector>

#include <IpOptionsList.hpp>

namespace landing {

class MemoOptionsList : public Ipopt::OptionsList {
 public:
  bool GetStringValue(const std::string& tag, std::string& value, const std::string& prefix) const override;
  bool GetEnumValue(const std::string& tag, Ipopt::Index& value, const std::string& prefix) const override;
  bool GetNumericValue(const std::string& tag, Ipopt::Number& value, const std::string& prefix) const override;
  bool GetIntegerValue(const std::string& tag, Ipopt::Index& value, const std::string& prefix) const override;

  bool SetStringValue(const std::string& tag, const std::string& value, bool allow_clobber = true,
                      bool dont_print = false) override;
  bool SetNumericValue(const std::string& tag, Ipopt::Number value, bool allow_clobber = true,
                       bool dont_print = false) override;
  bool SetIntegerValue(const std::string& tag, Ipopt::Index value, bool allow_clobber = true,
                       bool dont_print = false) override;
  bool UnsetValue(const std::string& tag) override;
  void clear() override;
  void SetRegisteredOptions(const Ipopt::SmartPtr<Ipopt::RegisteredOptions> reg_options) override;
  Ipopt::OptionsList& operator=(const Ipopt::OptionsList& source) override;

 private:
  template <class T>
  struct Answer {
    std::string prefix;
    bool found;
    T value;
  };
  template <class T>
  using Memo = std::unordered_map<std::string, std::vector<Answer<T>>>;  // by tag

  template <class T, class Lookup>
  static bool remembered(Memo<T>& memo, const std::string& tag, const std::string& prefix, T& value, Lookup lookup);
  void forget();

  mutable Memo<std::string> strings_;
  mutable Memo<Ipopt::Index> enums_, integers_;
  mutable Memo<Ipopt::Number> numbers_;
};

}  // namespace landing
